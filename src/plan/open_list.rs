//! The open list of A* and JPS: a radix heap (Ahuja, Mehlhorn, Orlin & Tarjan, 1990) over
//! integer keys, plus a stack for the nodes that tie with the minimum.
//!
//! A radix heap needs every key pushed to be at least the last one popped. A* with a consistent
//! heuristic pops `f` in non-decreasing order; the successors whose `f` equals the node being
//! expanded never enter the heap: they go on the stack and are expanded first, deepest first,
//! which is the usual tie-break toward higher `g`. Ties inside the heap pop last in, first out.
//! Pushes are O(1); a pop costs O(1) amortised plus a pass over one bucket, against O(log n)
//! sift-downs in a binary heap. A bit mask of the non-empty buckets finds the next one in one
//! instruction.

/// A queued node: its `f` in ticks and its cell index (16 bytes with padding).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Open {
    pub(crate) f: u64,
    pub(crate) index: u32,
}

const BUCKETS: usize = 65;

#[derive(Debug, Clone)]
pub(crate) struct OpenList {
    /// Bucket `b` holds keys whose highest bit differing from `last` is bit `b - 1`
    /// (bucket 0: equal to `last`).
    buckets: Vec<Vec<Open>>,
    /// Bit `b` is set when bucket `b < 64` is not empty (bucket 64, for keys 2^63 or more
    /// above the last, is checked directly: it is rare, and u64 shifts are one instruction).
    filled: u64,
    last: u64,
    /// Ties with the node being expanded, expanded before anything in the buckets.
    lane: Vec<Open>,
}

impl Default for OpenList {
    fn default() -> Self {
        OpenList { buckets: vec![Vec::new(); BUCKETS], filled: 0, last: 0, lane: Vec::new() }
    }
}

#[inline]
fn bucket(key: u64, last: u64) -> usize {
    (64 - (key ^ last).leading_zeros()) as usize
}

impl OpenList {
    pub(crate) fn clear(&mut self) {
        while self.filled != 0 {
            let b = self.filled.trailing_zeros() as usize;
            self.buckets[b].clear();
            self.filled &= self.filled - 1;
        }
        self.buckets[BUCKETS - 1].clear();
        self.last = 0;
        self.lane.clear();
    }

    /// Queues `entry`, found while expanding a node whose `f` is `f_min` (the open minimum).
    #[inline]
    pub(crate) fn push(&mut self, entry: Open, f_min: u64) {
        if entry.f <= f_min { self.lane.push(entry) } else { self.push_heap(entry) }
    }

    /// Queues `entry` in the heap (the start node, or any key not below the last popped; a
    /// lower one would be the minimum, and is queued as equal to the last).
    #[inline]
    pub(crate) fn push_heap(&mut self, entry: Open) {
        let f = entry.f.max(self.last);
        let b = bucket(f, self.last);
        self.buckets[b].push(Open { f, ..entry });
        if b < 64 {
            self.filled |= 1 << b;
        }
    }

    pub(crate) fn pop(&mut self) -> Option<Open> {
        if let Some(e) = self.lane.pop() {
            return Some(e);
        }
        if self.filled & 1 == 0 {
            // Every key in the lowest non-empty bucket moves to a lower one around its minimum.
            let i = match self.filled {
                0 if self.buckets[BUCKETS - 1].is_empty() => return None,
                0 => BUCKETS - 1,
                filled => filled.trailing_zeros() as usize,
            };
            let mut moved = std::mem::take(&mut self.buckets[i]);
            if i < 64 {
                self.filled &= !(1 << i);
            }
            let min = moved.iter().map(|e| e.f).min()?;
            self.last = min;
            // Locals, so that the mask stays in a register while the buckets grow.
            let (buckets, mut filled) = (&mut self.buckets, self.filled);
            for e in &moved {
                let b = bucket(e.f, min);
                buckets[b].push(*e);
                filled |= 1 << b;
            }
            self.filled = filled;
            // Give the emptied bucket its allocation back.
            moved.clear();
            self.buckets[i] = moved;
        }
        let e = self.buckets[0].pop();
        if self.buckets[0].is_empty() {
            self.filled &= !1;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    #[test]
    fn pops_in_key_order_when_pushes_never_go_below_the_last_pop() {
        let mut open = OpenList::default();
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
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for round in 0..50 {
            let (mut open, mut reference) = (OpenList::default(), BinaryHeap::new());
            let mut floor = next() >> (round % 3 * 20);
            for step in 0..2000u32 {
                if next() % 3 > 0 {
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
            open.clear();
            assert_eq!(open.pop(), None);
        }
    }
}
