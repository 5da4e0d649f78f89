//! The open list of A* and JPS: a radix heap (Ahuja, Mehlhorn, Orlin & Tarjan, 1990) over
//! integer keys, plus a stack for the nodes that tie with the minimum.
//!
//! A radix heap needs every key pushed to be at least the last one popped. A* with a consistent
//! heuristic pops `f` in non-decreasing order; the successors whose `f` equals the node being
//! expanded never enter the heap: they go on the stack and are expanded first, deepest first,
//! which is the usual tie-break toward higher `g`. Ties inside the heap pop last in, first out. Pushes are O(1); a pop costs O(1)
//! amortised plus a pass over one bucket, against O(log n) sift-downs in a binary heap.

/// A queued node: its `f` and `g` in ticks and its cell index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Open {
    pub(crate) f: u64,
    pub(crate) g: u64,
    pub(crate) index: u32,
}

const BUCKETS: usize = 65;

#[derive(Debug, Clone)]
pub(crate) struct OpenList {
    /// Bucket `b` holds keys whose highest bit differing from `last` is bit `b - 1`
    /// (bucket 0: equal to `last`).
    buckets: Vec<Vec<Open>>,
    last: u64,
    len: usize,
    /// Ties with the node being expanded, expanded before anything in the buckets.
    lane: Vec<Open>,
}

impl Default for OpenList {
    fn default() -> Self {
        OpenList { buckets: vec![Vec::new(); BUCKETS], last: 0, len: 0, lane: Vec::new() }
    }
}

#[inline]
fn bucket(key: u64, last: u64) -> usize {
    (64 - (key ^ last).leading_zeros()) as usize
}

impl OpenList {
    pub(crate) fn clear(&mut self) {
        if self.len > 0 {
            for b in &mut self.buckets {
                b.clear();
            }
        }
        self.last = 0;
        self.len = 0;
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
        self.buckets[bucket(f, self.last)].push(Open { f, ..entry });
        self.len += 1;
    }

    pub(crate) fn pop(&mut self) -> Option<Open> {
        if let Some(e) = self.lane.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let min = self.buckets[i].iter().map(|e| e.f).min()?;
            self.last = min;
            let moved = std::mem::take(&mut self.buckets[i]);
            for e in &moved {
                self.buckets[bucket(e.f, min)].push(*e);
            }
            // Give the emptied bucket its allocation back.
            let mut moved = moved;
            moved.clear();
            self.buckets[i] = moved;
        }
        self.len -= 1;
        self.buckets[0].pop()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_when_pushes_never_go_below_the_last_pop() {
        let mut open = OpenList::default();
        let keys = [(10, 3), (7, 1), (7, 5), (12, 0), (9, 9), (7, 2)];
        for (k, &(f, g)) in keys.iter().enumerate() {
            open.push_heap(Open { f, g, index: k as u32 });
        }
        let mut got = Vec::new();
        while let Some(e) = open.pop() {
            got.push((e.f, e.g));
            if e.f == 9 {
                open.push_heap(Open { f: 11, g: 0, index: 99 });
            }
        }
        let fs: Vec<u64> = got.iter().map(|&(f, _)| f).collect();
        assert_eq!(fs, [7, 7, 7, 9, 10, 11, 12]);
    }
}
