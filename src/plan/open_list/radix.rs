//! A radix heap (Ahuja, Mehlhorn, Orlin & Tarjan, 1990) over integer keys, for searches whose
//! steps have no useful bound (JPS's jumps cross the grid; D* Lite's keys, 128 bits wide).
//!
//! Every key pushed must be at least the last one popped, as A*'s are with a consistent
//! heuristic. Pushes are O(1); a pop costs O(1) amortised plus a pass over one bucket, and a
//! key moves down about three times before it is popped. A bit mask of the non-empty buckets
//! finds the next one in one instruction. Equal keys pop last in, first out.

use super::Open;

/// An unsigned key: `BITS + 1` buckets, and a mask of `BITS` bits for the buckets above 0.
pub(crate) trait RadixKey: Copy + Ord + Default + std::fmt::Debug {
    const BITS: usize;
    /// 0 when equal, else one more than the highest bit where the two differ.
    fn bucket(self, last: Self) -> usize;
    /// The mask with bucket `b` (at least 1) marked.
    fn mark(self, b: usize) -> Self;
    fn unmark(self, b: usize) -> Self;
    /// The lowest marked bucket, if any.
    fn lowest(self) -> Option<usize>;
}

macro_rules! radix_key {
    ($t:ty) => {
        impl RadixKey for $t {
            const BITS: usize = <$t>::BITS as usize;
            #[inline(always)]
            fn bucket(self, last: Self) -> usize {
                (<$t>::BITS - (self ^ last).leading_zeros()) as usize
            }
            #[inline(always)]
            fn mark(self, b: usize) -> Self {
                self | 1 << (b - 1)
            }
            #[inline(always)]
            fn unmark(self, b: usize) -> Self {
                self & !(1 << (b - 1))
            }
            #[inline(always)]
            fn lowest(self) -> Option<usize> {
                (self != 0).then(|| self.trailing_zeros() as usize + 1)
            }
        }
    };
}
radix_key!(u64);
radix_key!(u128);

#[derive(Debug, Clone)]
pub(crate) struct Radix<K = u64> {
    /// Bucket `b` holds keys whose highest bit differing from `last` is bit `b - 1`
    /// (bucket 0: equal to `last`).
    buckets: Vec<Vec<Open<K>>>,
    /// Bit `b - 1` is set when bucket `b` is not empty.
    filled: K,
    last: K,
}

impl<K: RadixKey> Default for Radix<K> {
    fn default() -> Self {
        Radix { buckets: vec![Vec::new(); K::BITS + 1], filled: K::default(), last: K::default() }
    }
}

impl<K: RadixKey> Radix<K> {
    pub(crate) fn clear(&mut self) {
        while let Some(b) = self.filled.lowest() {
            self.buckets[b].clear();
            self.filled = self.filled.unmark(b);
        }
        self.buckets[0].clear();
        self.last = K::default();
    }

    /// The key of the minimum last found: every key queued is at least this.
    #[inline]
    pub(crate) fn last(&self) -> K {
        self.last
    }

    /// Queues `entry`; a key below the last popped is queued as equal to it.
    #[inline]
    pub(crate) fn push(&mut self, entry: Open<K>) {
        let f = entry.f.max(self.last);
        let b = f.bucket(self.last);
        self.buckets[b].push(Open { f, ..entry });
        if b > 0 {
            self.filled = self.filled.mark(b);
        }
    }

    /// Bucket 0 holding the smallest keys queued (all equal to [`last`](Self::last)), for the
    /// caller to take from, or `None` when nothing is queued. Entries that fail `keep` (stale
    /// ones, in a queue that deletes lazily) are dropped as their bucket is spread.
    #[inline]
    pub(crate) fn lowest(&mut self, mut keep: impl FnMut(&Open<K>) -> bool) -> Option<&mut Vec<Open<K>>> {
        while self.buckets[0].is_empty() {
            // Every key in the lowest non-empty bucket moves to a lower one around its minimum.
            let i = self.filled.lowest()?;
            let mut moved = std::mem::take(&mut self.buckets[i]);
            self.filled = self.filled.unmark(i);
            moved.retain(&mut keep);
            if let Some(min) = moved.iter().map(|e| e.f).min() {
                self.last = min;
                for e in &moved {
                    let b = e.f.bucket(min);
                    self.buckets[b].push(*e);
                    if b > 0 {
                        self.filled = self.filled.mark(b);
                    }
                }
            }
            // Give the emptied bucket its allocation back.
            moved.clear();
            self.buckets[i] = moved;
        }
        Some(&mut self.buckets[0])
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Open<K>> {
        self.lowest(|_| true)?.pop()
    }
}
