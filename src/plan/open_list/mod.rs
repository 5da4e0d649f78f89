//! The open list of A*, JPS and D* Lite: a stack for the nodes that tie with the minimum, in
//! front of a bucket ring ([`ring`]) when the search's steps are bounded, as A*'s are, or a
//! radix heap ([`radix`]) when they are not, as JPS's jumps and D* Lite's requeued keys are not
//! (on D* Lite's ranks the ring, with a far list, took twice the radix heap's time).
//!
//! With a consistent heuristic A* pops `f` in non-decreasing order. The successors whose `f`
//! equals the node being expanded never enter the buckets: they go on the stack and are
//! expanded first, deepest first, which is the usual tie-break toward higher `g`. Measured on
//! the Moving AI maps, side by side with the `pathfinding` crate's `astar`: the radix heap took
//! A* from 0.7 x (a binary heap) to about 3.0 x, the ring to about 3.2 x (median over the maps);
//! for JPS, whose jumps make ring buckets wide and crowded, the radix heap stays twice as fast
//! on a 4096 x 4096 map.

mod radix;
mod ring;

/// A queued node: its `f` in ticks (D* Lite: its rank) and its cell index (16 bytes with
/// padding).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Open {
    pub(crate) f: u64,
    pub(crate) index: u32,
}

/// The widest span, in ticks, kept in the ring: 16 straight moves.
const RING_SPAN: u64 = 16 << 32;

#[derive(Debug, Clone, Default)]
pub(crate) struct OpenList {
    ring: ring::Ring,
    radix: radix::Radix,
    use_ring: bool,
    /// Ties with the node being expanded, expanded before anything in the buckets.
    lane: Vec<Open>,
}

impl OpenList {
    /// Becomes a copy of `source` in its own storage.
    pub(crate) fn copy_from(&mut self, source: &Self) {
        self.ring.copy_from(&source.ring);
        self.radix.copy_from(&source.radix);
        self.use_ring = source.use_ring;
        self.lane.clone_from(&source.lane);
    }

    /// Empties the list for a search whose keys, at any time, lie within `span` of the
    /// smallest one (twice the dearest step, with a consistent heuristic).
    pub(crate) fn clear(&mut self, span: u64) {
        // Both: the one not used last search is already empty, which costs a few instructions.
        self.lane.clear();
        self.ring.clear(span);
        self.radix.clear();
        self.use_ring = span <= RING_SPAN;
    }

    /// Queues `entry`, found while expanding a node whose `f` is `f_min` (the open minimum).
    #[inline(always)]
    pub(crate) fn push(&mut self, entry: Open, f_min: u64) {
        if entry.f <= f_min { self.lane.push(entry) } else { self.push_heap(entry) }
    }

    /// Queues `entry` behind the stack (the start node, or any key not below the last popped;
    /// a lower one would be the minimum, and is queued as equal to the last).
    #[inline(always)]
    pub(crate) fn push_heap(&mut self, entry: Open) {
        if self.use_ring { self.ring.push(entry) } else { self.radix.push(entry) }
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Open> {
        self.pop_with(radix::Radix::pop)
    }

    /// [`pop`](Self::pop), the radix heap's common case inlined ([`radix::Radix::pop_inlined`]).
    #[inline(always)]
    pub(crate) fn pop_inlined(&mut self) -> Option<Open> {
        self.pop_with(radix::Radix::pop_inlined)
    }

    #[inline(always)]
    fn pop_with(&mut self, radix_pop: impl FnOnce(&mut radix::Radix) -> Option<Open>) -> Option<Open> {
        match self.lane.pop() {
            Some(e) => Some(e),
            None if self.use_ring => self.ring.pop(),
            None => radix_pop(&mut self.radix),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    /// A small seeded generator (xorshift64) for the random sequences.
    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    #[test]
    fn pops_in_key_order_when_pushes_never_go_below_the_last_pop() {
        let mut open = OpenList::default();
        open.clear(4);
        let keys = [10, 7, 7, 12, 9, 7];
        for (k, &f) in keys.iter().enumerate() {
            open.push_heap(Open { f, index: k as u32 });
        }
        let mut got = Vec::new();
        while let Some(e) = open.pop() {
            got.push(e.f);
            if e.f == 9 {
                open.push_heap(Open { f: 11, index: 99 });
            }
        }
        assert_eq!(got, [7, 7, 7, 9, 10, 11, 12]);
    }

    /// Random monotone pushes and pops, large keys and ties included, against a binary heap.
    #[test]
    fn agrees_with_a_binary_heap_on_monotone_sequences() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for round in 0..50 {
            let (mut open, mut reference) = (OpenList::default(), BinaryHeap::new());
            // Spans too small for the steps too, which the far keys must absorb; the last one
            // is the radix heap's.
            open.clear([12_000_000_000, 1 << 20, 3, 1 << 50][round % 4]);
            let mut floor = next() >> (round % 3 * 20);
            for step in 0..2000u32 {
                if !next().is_multiple_of(3) {
                    // Steps like A*'s: a few straight or diagonal moves of 2^32 ticks, or none.
                    let f = floor + (next() % 4) * (next() % 3_000_000_000);
                    open.push_heap(Open { f, index: step });
                    reference.push(Reverse(f));
                } else {
                    let (a, b) = (open.pop().map(|e| e.f), reference.pop().map(|r| r.0));
                    assert_eq!(a, b, "round {round}, step {step}");
                    floor = a.unwrap_or(floor);
                }
            }
            while let Some(Reverse(f)) = reference.pop() {
                assert_eq!(open.pop().map(|e| e.f), Some(f));
            }
            assert_eq!(open.pop(), None);
            open.clear(1);
            assert_eq!(open.pop(), None);
        }
    }

    /// A list copied into one that held other keys (in either kind of buckets, far keys and ties
    /// included) pops what the original pops, entry for entry, and so does a clone.
    #[test]
    fn a_list_copied_into_another_pops_as_the_original() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        for (round, span) in [12_000_000_000u64, 3, 1 << 50, 1 << 20].into_iter().enumerate() {
            let (mut original, mut other) = (OpenList::default(), OpenList::default());
            original.clear(span);
            // The other list, of the other kind, holds keys of its own.
            other.clear([1 << 50, 12_000_000_000][round % 2]);
            for k in 0..300 {
                other.push_heap(Open { f: next() % 1_000_000, index: k });
            }
            let mut floor = 0;
            for step in 0..1500u32 {
                if !next().is_multiple_of(3) {
                    let f = floor + (next() % 4) * (next() % 3_000_000_000);
                    original.push(Open { f, index: step }, floor);
                } else if let Some(e) = original.pop() {
                    floor = e.f;
                }
            }
            other.copy_from(&original);
            let copy = original.clone();
            let drain = |list: &mut OpenList| std::iter::from_fn(|| list.pop()).collect::<Vec<_>>();
            let want = drain(&mut original);
            assert!(want.len() > 100, "round {round}");
            assert_eq!(drain(&mut other), want, "round {round}");
            assert_eq!(drain(&mut copy.clone()), want, "round {round}");
        }
    }
}
