//! The open list of A* and JPS: a ring of buckets over integer keys (a bucket queue, Dial
//! 1969, with buckets a range of keys wide), plus a stack for the nodes that tie with the
//! minimum.
//!
//! With a consistent heuristic A* pops `f` in non-decreasing order, and every key in the list
//! lies within two of the search's dearest steps of the smallest: a ring of 4096 buckets, each
//! `2^shift` ticks wide, covers that span, so a push is O(1) and each node is touched once more,
//! when its bucket becomes the current one and is sorted (buckets hold a handful of keys). The
//! successors whose `f` equals the node being expanded never enter the buckets: they go on the
//! stack and are expanded first, deepest first, which is the usual tie-break toward higher
//! `g`; equal keys in a bucket also pop newest first. Keys beyond the ring (an inconsistent
//! heuristic, or a span declared too small) wait in a list of their own until it reaches them.
//! Measured against the radix heap this replaced (Ahuja, Mehlhorn, Orlin & Tarjan, 1990), which
//! moved each key about three times between its 65 buckets: A* on the Moving AI game maps went
//! from about 3.0 x to about 3.4 x the `pathfinding` crate's `astar`.

/// A queued node: its `f` in ticks and its cell index (16 bytes with padding).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Open {
    pub(crate) f: u64,
    pub(crate) index: u32,
}

/// Buckets in the ring (a power of two).
const LOG_RING: u32 = 12;
const RING: usize = 1 << LOG_RING;

#[derive(Debug, Clone)]
pub(crate) struct OpenList {
    /// Bucket `q mod RING` holds the keys `f` with `f >> shift == q`, for `q` from `cur` to
    /// `cur + RING - 1`; the current one (`q == cur`) is sorted, largest first.
    ring: Vec<Vec<Open>>,
    /// Bit `b` is set when bucket `b` is not empty.
    filled: Vec<u64>,
    shift: u32,
    cur: u64,
    last: u64,
    /// Keys beyond the ring (only when a search's steps outgrow the span it declared).
    far: Vec<Open>,
    far_min: u64,
    /// Ties with the node being expanded, expanded before anything in the buckets.
    lane: Vec<Open>,
}

impl Default for OpenList {
    fn default() -> Self {
        OpenList {
            ring: vec![Vec::new(); RING],
            filled: vec![0; RING / 64],
            shift: 0,
            cur: 0,
            last: 0,
            far: Vec::new(),
            far_min: u64::MAX,
            lane: Vec::new(),
        }
    }
}

impl OpenList {
    /// Empties the list for a search whose keys, at any time, lie within `span` of the
    /// smallest one (twice the dearest step, with a consistent heuristic).
    pub(crate) fn clear(&mut self, span: u64) {
        for (w, word) in self.filled.iter_mut().enumerate() {
            while *word != 0 {
                self.ring[w * 64 + word.trailing_zeros() as usize].clear();
                *word &= *word - 1;
            }
        }
        // Buckets wide enough that the ring covers the span.
        self.shift = (64 - span.leading_zeros()).saturating_sub(LOG_RING - 1);
        self.cur = 0;
        self.last = 0;
        self.far.clear();
        self.far_min = u64::MAX;
        self.lane.clear();
    }

    /// Queues `entry`, found while expanding a node whose `f` is `f_min` (the open minimum).
    #[inline]
    pub(crate) fn push(&mut self, entry: Open, f_min: u64) {
        if entry.f <= f_min { self.lane.push(entry) } else { self.push_bucket(entry) }
    }

    /// Queues `entry` in the buckets (the start node, or any key not below the last popped; a
    /// lower one would be the minimum, and is queued as equal to the last).
    #[inline]
    pub(crate) fn push_heap(&mut self, entry: Open) {
        self.push_bucket(entry);
    }

    #[inline]
    fn push_bucket(&mut self, entry: Open) {
        let f = entry.f.max(self.last);
        let entry = Open { f, ..entry };
        let q = f >> self.shift;
        if q >= self.cur + RING as u64 {
            self.far_min = self.far_min.min(f);
            self.far.push(entry);
            return;
        }
        let b = q as usize & (RING - 1);
        let bucket = &mut self.ring[b];
        if q == self.cur {
            // Keep the current bucket sorted; among equal keys the newest pops first.
            let at = bucket.partition_point(|e| e.f >= f);
            bucket.insert(at, entry);
        } else {
            bucket.push(entry);
        }
        self.filled[b >> 6] |= 1 << (b & 63);
    }

    pub(crate) fn pop(&mut self) -> Option<Open> {
        if let Some(e) = self.lane.pop() {
            return Some(e);
        }
        loop {
            let b = self.cur as usize & (RING - 1);
            if let Some(e) = self.ring[b].pop() {
                if self.ring[b].is_empty() {
                    self.filled[b >> 6] &= !(1 << (b & 63));
                }
                self.last = e.f;
                return Some(e);
            }
            // The current bucket is empty: on to the next non-empty one, or to the far keys.
            match self.next_filled(b) {
                Some(next) => self.cur += ((next + RING - b) & (RING - 1)) as u64,
                None if self.far.is_empty() => return None,
                None => self.cur = self.far_min >> self.shift,
            }
            if self.far_min >> self.shift < self.cur + RING as u64 {
                self.take_far();
            }
            let b = self.cur as usize & (RING - 1);
            self.ring[b].sort_by(|x, y| y.f.cmp(&x.f));
        }
    }

    /// The first non-empty bucket after `b`, going round the ring.
    fn next_filled(&self, b: usize) -> Option<usize> {
        let words = self.filled.len();
        let (w0, bit) = (b >> 6, b & 63);
        let above = self.filled[w0] & ((u64::MAX << bit) << 1);
        if above != 0 {
            return Some(w0 * 64 + above.trailing_zeros() as usize);
        }
        (1..=words).map(|k| (w0 + k) % words).find_map(|w| {
            let word = self.filled[w];
            (word != 0).then(|| w * 64 + word.trailing_zeros() as usize)
        })
    }

    /// Moves the far keys that now fit into the ring.
    fn take_far(&mut self) {
        let far = std::mem::take(&mut self.far);
        self.far_min = u64::MAX;
        let limit = self.cur + RING as u64;
        for e in far {
            let q = e.f >> self.shift;
            if q < limit {
                let b = q as usize & (RING - 1);
                self.ring[b].push(e);
                self.filled[b >> 6] |= 1 << (b & 63);
            } else {
                self.far_min = self.far_min.min(e.f);
                self.far.push(e);
            }
        }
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
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for round in 0..50 {
            let (mut open, mut reference) = (OpenList::default(), BinaryHeap::new());
            // Spans too small for the steps too, which the far keys must absorb.
            open.clear([12_000_000_000, 1 << 20, 3][round % 3]);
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
            open.clear(1);
            assert_eq!(open.pop(), None);
        }
    }
}
