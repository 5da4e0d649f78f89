//! A ring of buckets over integer keys (a bucket queue, Dial 1969, each bucket a range of
//! keys wide), for searches whose keys all lie within a known span of the smallest.
//!
//! A ring of 256 buckets, each `2^shift` ticks wide, covers the span, so a push is O(1) and a
//! key is touched once more, when its bucket becomes the current one and is sorted (the
//! buckets of A* hold a handful of keys; keys pushed into the current bucket are inserted in
//! order). Measured against 64 to 4096 buckets on the Moving AI game maps, 256 was fastest:
//! fewer, fuller buckets cost sorted inserts, more of them cost cache misses. Equal keys pop
//! newest first. Keys beyond the ring (an inconsistent heuristic, or a span declared too small)
//! wait in a list of their own until the ring reaches them.

use super::Open;

/// A key in a bucket of the ring: its low `shift` bits (the bucket holds the rest) and its cell,
/// 8 bytes where an [`Open`] takes 16 with its padding, so a bucket's sort and pops move half
/// the bytes. The ring's span is at most [`RING_SPAN`](super::RING_SPAN), so `shift` is at
/// most 30 and the low bits fit.
#[derive(Debug, Clone, Copy)]
struct Slot {
    low: u32,
    index: u32,
}

/// Buckets in the ring (a power of two).
const LOG_RING: u32 = 8;
const RING: usize = 1 << LOG_RING;
/// Words of the mask of filled buckets.
const WORDS: usize = RING / 64;

#[derive(Debug, Clone)]
pub(super) struct Ring {
    /// Bucket `q mod RING` holds the keys `f` with `f >> shift == q`, for `q` from `cur` to
    /// `cur + RING - 1`; the current one (`q == cur`) is sorted, largest first.
    ring: Vec<Vec<Slot>>,
    /// Bit `b` is set when bucket `b` is not empty. An array: its length a constant, the
    /// search round it is a mask, not a division.
    filled: [u64; WORDS],
    shift: u32,
    /// A key's low `shift` bits, as a mask.
    low_mask: u64,
    cur: u64,
    last: u64,
    /// Keys beyond the ring (only when a search's steps outgrow the span it declared).
    far: Vec<Open>,
    far_min: u64,
}

impl Default for Ring {
    fn default() -> Self {
        Ring {
            ring: vec![Vec::new(); RING],
            filled: [0; WORDS],
            shift: 0,
            low_mask: 0,
            cur: 0,
            last: 0,
            far: Vec::new(),
            far_min: u64::MAX,
        }
    }
}

impl Ring {
    /// Empties the list for a search whose keys, at any time, lie within `span` of the
    /// smallest one (twice the dearest step, with a consistent heuristic).
    pub(super) fn clear(&mut self, span: u64) {
        for (w, word) in self.filled.iter_mut().enumerate() {
            while *word != 0 {
                self.ring[w * 64 + word.trailing_zeros() as usize].clear();
                *word &= *word - 1;
            }
        }
        // Buckets wide enough that the ring covers the span.
        self.shift = (64 - span.leading_zeros()).saturating_sub(LOG_RING - 1);
        self.low_mask = (1u64 << self.shift.min(63)) - 1;
        self.cur = 0;
        self.last = 0;
        self.far.clear();
        self.far_min = u64::MAX;
    }

    /// Becomes a copy of `source` in its own buckets, copying the filled ones only (see the
    /// radix heap's).
    pub(super) fn copy_from(&mut self, source: &Self) {
        self.clear(0);
        for (w, &word) in source.filled.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                let b = w * 64 + word.trailing_zeros() as usize;
                self.ring[b].extend_from_slice(&source.ring[b]);
                word &= word - 1;
            }
        }
        self.filled = source.filled;
        self.shift = source.shift;
        self.low_mask = source.low_mask;
        self.cur = source.cur;
        self.last = source.last;
        self.far.clone_from(&source.far);
        self.far_min = source.far_min;
    }

    /// Queues `entry`; a key below the last popped is queued as equal to it.
    #[inline(always)]
    pub(super) fn push(&mut self, entry: Open) {
        let entry = Open { f: entry.f.max(self.last), ..entry };
        let q = entry.f >> self.shift;
        // The usual case, a key in a later bucket of the ring, inlined; the rest out of line.
        if q > self.cur && q < self.cur + RING as u64 {
            self.append(q as usize & (RING - 1), entry);
        } else {
            self.push_rare(entry, q);
        }
    }

    /// A key in the current bucket (kept sorted) or beyond the ring.
    #[inline(never)]
    fn push_rare(&mut self, entry: Open, q: u64) {
        if q >= self.cur + RING as u64 {
            self.far_min = self.far_min.min(entry.f);
            self.far.push(entry);
            return;
        }
        let b = q as usize & (RING - 1);
        let slot = self.slot(entry);
        let bucket = &mut self.ring[b];
        // Among equal keys the newest pops first.
        let at = bucket.partition_point(|e| e.low >= slot.low);
        bucket.insert(at, slot);
        self.filled[b >> 6] |= 1 << (b & 63);
    }

    /// The smallest key, newest first among equals: from the current bucket inlined, the move
    /// to the next one out of line.
    #[inline(always)]
    pub(super) fn pop(&mut self) -> Option<Open> {
        match self.pop_current() {
            Some(e) => Some(e),
            None => self.pop_next(),
        }
    }

    #[inline(always)]
    fn pop_current(&mut self) -> Option<Open> {
        let b = self.cur as usize & (RING - 1);
        let slot = self.ring[b].pop()?;
        if self.ring[b].is_empty() {
            self.filled[b >> 6] &= !(1 << (b & 63));
        }
        // Every key in the current bucket has `cur` above its low bits.
        let e = Open { f: self.cur << self.shift | slot.low as u64, index: slot.index };
        self.last = e.f;
        Some(e)
    }

    /// Adds `entry` at the end of bucket `b` (not the current one, which is kept sorted).
    #[inline(always)]
    fn append(&mut self, b: usize, entry: Open) {
        let slot = self.slot(entry);
        self.ring[b].push(slot);
        self.filled[b >> 6] |= 1 << (b & 63);
    }

    /// `entry` as its bucket holds it.
    #[inline(always)]
    fn slot(&self, entry: Open) -> Slot {
        debug_assert!(self.shift <= 32, "a ring wider than RING_SPAN would lose a key's bits");
        Slot { low: (entry.f & self.low_mask) as u32, index: entry.index }
    }

    #[inline(never)]
    fn pop_next(&mut self) -> Option<Open> {
        loop {
            if let Some(e) = self.pop_current() {
                return Some(e);
            }
            let b = self.cur as usize & (RING - 1);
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
            sort_largest_first(&mut self.ring[b]);
        }
    }

    /// The first non-empty bucket after `b`, going round the ring: in `b`'s word above it, or
    /// else in the first non-empty word after `b`'s, found from a mask of the words (`b`'s own
    /// last, for the buckets below `b`). A search whose keys step across words, as a maze's
    /// do, took a mispredicted branch in three pops of four walking the words one by one.
    #[inline]
    fn next_filled(&self, b: usize) -> Option<usize> {
        let (w0, bit) = (b >> 6, b & 63);
        let above = self.filled[w0] & ((u64::MAX << bit) << 1);
        if above != 0 {
            return Some(w0 * 64 + above.trailing_zeros() as usize);
        }
        let words = (0..WORDS).fold(0u32, |m, w| m | ((self.filled[w] != 0) as u32) << w);
        if words == 0 {
            return None;
        }
        // The words after w0 first, w0 itself last: rotated so that word w0 + 1 is bit 0.
        let rotated = (words | words << WORDS) >> (w0 + 1);
        let w = (w0 + 1 + rotated.trailing_zeros() as usize) % WORDS;
        Some(w * 64 + self.filled[w].trailing_zeros() as usize)
    }

    /// Moves the far keys that now fit into the ring.
    fn take_far(&mut self) {
        let far = std::mem::take(&mut self.far);
        self.far_min = u64::MAX;
        let limit = self.cur + RING as u64;
        for e in far {
            let q = e.f >> self.shift;
            if q < limit {
                self.append(q as usize & (RING - 1), e);
            } else {
                self.far_min = self.far_min.min(e.f);
                self.far.push(e);
            }
        }
    }
}

/// Sorts a bucket largest key first, equal keys in the order they came (so that the newest pops
/// first): by insertion for the few keys a bucket usually holds, where the standard library's
/// stable sort spent more in its set-up than in sorting (graded costs spread a search's keys
/// over more of each bucket).
#[inline]
fn sort_largest_first(bucket: &mut [Slot]) {
    if bucket.len() > 24 {
        bucket.sort_by_key(|e| std::cmp::Reverse(e.low));
        return;
    }
    for i in 1..bucket.len() {
        let e = bucket[i];
        let mut j = i;
        while j > 0 && bucket[j - 1].low < e.low {
            bucket[j] = bucket[j - 1];
            j -= 1;
        }
        bucket[j] = e;
    }
}
