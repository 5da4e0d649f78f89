//! JPS's search state.

use crate::plan::open_list::{Open, OpenList};

/// JPS's search state, reusable across queries on grids of any size: a jump point's parent is
/// another jump point, any distance away, so each record holds it whole beside the `g` and a
/// generation stamp that marks which records belong to the current search (a new query costs
/// nothing per cell). A*, whose parents are neighbours, keeps leaner records of its own.
#[derive(Debug, Default, Clone)]
pub(crate) struct SearchSpace {
    /// One record per cell, so that a cell's g, parent and stamp share a cache line.
    nodes: Vec<Node>,
    /// Even; a node stamped `generation` was reached in this search, `generation + 1` expanded.
    generation: u32,
    open: OpenList,
}

/// A cell's search state; valid only when `stamp` is of the current generation.
#[derive(Debug, Clone, Copy)]
struct Node {
    g: u64,
    parent: u32,
    stamp: u32,
}

impl SearchSpace {
    /// Starts a search over `cells` cells whose dearest step costs `step` ticks.
    pub(crate) fn begin(&mut self, cells: usize, step: u64) {
        if self.nodes.len() != cells {
            self.nodes = vec![Node { g: u64::MAX, parent: u32::MAX, stamp: 0 }; cells];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(2);
        if self.generation == 0 {
            self.nodes.iter_mut().for_each(|n| n.stamp = 0);
            self.generation = 2;
        }
        // With a consistent heuristic a successor's f exceeds the minimum by at most two steps.
        self.open.clear(step.saturating_mul(2));
    }

    /// The parent of a cell reached in this search (`u32::MAX` for the start).
    #[inline]
    pub(crate) fn parent(&self, i: usize) -> u32 {
        self.nodes[i].parent
    }

    /// The next node to expand.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Open> {
        self.open.pop()
    }

    /// Queues the first node of a search.
    pub(crate) fn push_start(&mut self, entry: Open) {
        self.open.push_heap(entry);
    }

    /// Queues a node; `f_min` is the `f` of the node being expanded (the open list's minimum).
    #[inline]
    pub(crate) fn push(&mut self, entry: Open, f_min: u64) {
        self.open.push(entry, f_min);
    }

    /// The cell's cost so far, `u64::MAX` if this search has not reached it.
    #[inline]
    pub(crate) fn g(&self, i: usize) -> u64 {
        let n = self.nodes[i];
        let unreached = (n.stamp | 1 != self.generation | 1) as u64;
        n.g | unreached.wrapping_neg()
    }

    /// Records a cheaper way to a cell; it is open again if it was expanded.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, g: u64, parent: u32) {
        self.nodes[i] = Node { g, parent, stamp: self.generation };
    }

    /// Marks a reached cell expanded; false when it already was (its entry was a stale
    /// duplicate, left in the open list when a cheaper one was pushed).
    #[inline]
    pub(crate) fn expand(&mut self, i: usize) -> bool {
        let stamp = &mut self.nodes[i].stamp;
        let fresh = *stamp == self.generation;
        *stamp = self.generation | 1;
        fresh
    }
}
