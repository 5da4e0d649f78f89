//! A radix heap (Ahuja, Mehlhorn, Orlin & Tarjan, 1990) over integer keys, for searches whose
//! steps have no useful bound (JPS's jumps cross the grid).
//!
//! Every key pushed must be at least the last one popped, as A*'s are with a consistent
//! heuristic. Pushes are O(1); a pop costs O(1) amortised plus a pass over one bucket, and a
//! key moves down about three times before it is popped. A bit mask of the non-empty buckets
//! finds the next one in one instruction. Equal keys pop last in, first out.

use super::Open;

const BUCKETS: usize = 65;

#[derive(Debug, Clone)]
pub(super) struct Radix {
    /// Bucket `b` holds keys whose highest bit differing from `last` is bit `b - 1`
    /// (bucket 0: equal to `last`). An array, so that a bucket's index needs no bounds check.
    buckets: [Vec<Open>; BUCKETS],
    /// Bit `b` is set when bucket `b < 64` is not empty (bucket 64, for keys 2^63 or more
    /// above the last, is checked directly: it is rare, and u64 shifts are one instruction).
    filled: u64,
    last: u64,
}

impl Default for Radix {
    fn default() -> Self {
        Radix { buckets: std::array::from_fn(|_| Vec::new()), filled: 0, last: 0 }
    }
}

#[inline]
fn bucket(key: u64, last: u64) -> usize {
    (64 - (key ^ last).leading_zeros()) as usize
}

impl Radix {
    pub(super) fn clear(&mut self) {
        while self.filled != 0 {
            let b = self.filled.trailing_zeros() as usize;
            self.buckets[b].clear();
            self.filled &= self.filled - 1;
        }
        self.buckets[BUCKETS - 1].clear();
        self.last = 0;
    }

    /// Becomes a copy of `source` in its own buckets, copying the filled ones only (a clone
    /// allocates all 65): D* Lite copies a batch's first search into each drive's planner
    /// ([`OnlinePlanner::restore`](crate::plan::online::OnlinePlanner)).
    pub(super) fn copy_from(&mut self, source: &Self) {
        self.clear();
        let mut filled = source.filled;
        while filled != 0 {
            let b = filled.trailing_zeros() as usize;
            self.buckets[b].extend_from_slice(&source.buckets[b]);
            filled &= filled - 1;
        }
        self.buckets[BUCKETS - 1].extend_from_slice(&source.buckets[BUCKETS - 1]);
        self.filled = source.filled;
        self.last = source.last;
    }

    /// Queues `entry`; a key below the last popped is queued as equal to it.
    #[inline]
    pub(super) fn push(&mut self, entry: Open) {
        let f = entry.f.max(self.last);
        let b = bucket(f, self.last);
        self.buckets[b].push(Open { f, ..entry });
        if b < 64 {
            self.filled |= 1 << b;
        }
    }

    /// [`pop`](Self::pop) with its common case, a key in bucket 0, inlined: for D* Lite, whose
    /// search is one function (set B at radius 5: 2 % fewer instructions). Replanning's A* on
    /// set B ran 1.3 % more with it, and 2.8 % more with all of `pop` inlined, so it calls `pop`.
    #[inline(always)]
    pub(super) fn pop_inlined(&mut self) -> Option<Open> {
        if self.filled & 1 == 0 { self.pop() } else { self.pop_lowest() }
    }

    /// Pops bucket 0, which is not empty.
    #[inline(always)]
    fn pop_lowest(&mut self) -> Option<Open> {
        let e = self.buckets[0].pop();
        if self.buckets[0].is_empty() {
            self.filled &= !1;
        }
        e
    }

    pub(super) fn pop(&mut self) -> Option<Open> {
        if self.filled & 1 == 0 {
            // Every key in the lowest non-empty bucket moves to a lower one around its minimum.
            let i = match self.filled {
                0 if self.buckets[BUCKETS - 1].is_empty() => return None,
                0 => BUCKETS - 1,
                filled => filled.trailing_zeros() as usize,
            };
            if i < 64 {
                self.filled &= !(1 << i);
            }
            // The lower buckets, all empty, and the one to empty into them.
            let (lower, rest) = self.buckets.split_at_mut(i);
            let moved = &mut rest[0];
            if moved.len() == 1 {
                // Alone, it is the minimum, which would move to bucket 0 and be popped (a fifth
                // of the buckets emptied in the report).
                let e = moved.pop()?;
                self.last = e.f;
                return Some(e);
            }
            let min = moved.iter().map(|e| e.f).min()?;
            self.last = min;
            // The mask in a register: a push that grows its bucket is a call, after which a
            // field would be read again.
            let mut filled = self.filled;
            for e in moved.iter() {
                let b = bucket(e.f, min);
                lower[b].push(*e);
                filled |= 1 << b;
            }
            self.filled = filled;
            moved.clear();
        }
        self.pop_lowest()
    }
}
