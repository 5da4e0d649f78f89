//! Free cells as bits, 64 to a word, so that a straight scan of JPS tests 64 cells at a time
//! (the block-based scan of Harabor & Grastien, ICAPS 2014).

use crate::grid::OccupancyGrid;

/// Free cells as bits, 64 to a word, row by row, and again column by column (the transpose), so
/// that a straight scan tests 64 cells at a time. Bits beyond the grid are walls.
#[derive(Debug, Clone)]
pub(super) struct Bits {
    pub(super) version: (u64, u64),
    pub(super) rows: BitRows,
    pub(super) cols: BitRows,
}

impl Bits {
    /// One pass in memory order, filling the rows and their transpose together.
    pub(super) fn of(grid: &OccupancyGrid) -> Self {
        let spec = grid.spec();
        let (c, r) = (spec.cols() as i32, spec.rows() as i32);
        let (mut rows, mut cols) = (BitRows::empty(c, r), BitRows::empty(r, c));
        for (y, costs) in grid.costs().chunks_exact(c as usize).enumerate() {
            for (x, &cost) in costs.iter().enumerate() {
                if !crate::grid::cost::is_obstacle(cost) {
                    rows.set(x as i32, y as i32);
                    cols.set(y as i32, x as i32);
                }
            }
        }
        Bits { version: grid.version(), rows, cols }
    }
}

/// The lines of bits inside a frame of walls: a line of zero words above and below, a zero word
/// before and after each line (and the bits past `len` in a line's last word zero), so that a
/// read one cell or one word off the grid needs no test. JPS reads only there: every cell it
/// asks about is a cell of the grid or a neighbour of one.
#[derive(Debug, Clone)]
pub(super) struct BitRows {
    /// Cells per line.
    len: i32,
    lines: i32,
    /// Words per line, without the frame.
    words: usize,
    /// Words per line, with the frame (`words + 2`).
    stride: usize,
    /// Line `l`, word `w` (both from -1, the frame) at `(l + 1) * stride + (w + 1)`.
    bits: Vec<u64>,
}

impl BitRows {
    fn empty(len: i32, lines: i32) -> Self {
        let words = (len as usize).div_ceil(64);
        let stride = words + 2;
        BitRows { len, lines, words, stride, bits: vec![0u64; stride * (lines as usize + 2)] }
    }

    /// The entry of line `line` (from -1, the frame) at framed word `framed` (0 the frame's
    /// word before the line, 1 the line's first): the one place that knows the layout.
    #[inline(always)]
    fn at(&self, line: i32, framed: usize) -> usize {
        (line + 1) as usize * self.stride + framed
    }

    #[inline(always)]
    fn set(&mut self, x: i32, line: i32) {
        let i = self.at(line, (x as usize >> 6) + 1);
        self.bits[i] |= 1 << (x & 63);
    }

    /// Word `w` of line `line`, for `line` from -1 to `lines` and `w` up to `words`; outside the
    /// grid, walls.
    #[inline(always)]
    fn word(&self, line: i32, w: usize) -> u64 {
        self.bits[self.at(line, w + 1)]
    }

    /// Word `w - 1` of line `line` (the frame's, for `w` 0).
    #[inline(always)]
    fn word_before(&self, line: i32, w: usize) -> u64 {
        self.bits[self.at(line, w)]
    }

    /// Whether cell `x` of line `line` is free, for `x` from -1 to `len` and `line` from -1 to
    /// `lines` (a cell of the grid or a neighbour of one): outside the grid, no.
    #[inline(always)]
    pub(super) fn free(&self, x: i32, line: i32) -> bool {
        debug_assert!((-1..=self.len).contains(&x) && (-1..=self.lines).contains(&line), "({x}, {line})");
        (self.bits[self.at(line, ((x >> 6) + 1) as usize)] >> (x & 63)) & 1 == 1
    }

    /// Scans line `line` from `x` in direction `d` (+1 or -1): the first cell that has a forced
    /// neighbour in an adjacent line (free there, blocked behind it), or `goal_x`, before a wall.
    pub(super) fn scan(&self, line: i32, x: i32, d: i32, goal_x: Option<i32>) -> Option<i32> {
        if x < 0 || x >= self.len {
            return None;
        }
        let mut w = (x as usize) >> 6;
        let first = (x & 63) as u32;
        loop {
            let here = self.word(line, w);
            let (up, down) = (self.word(line + 1, w), self.word(line - 1, w));
            let stop = if d > 0 {
                // Behind is x - 1: shift up, carrying the previous word's top bit.
                let behind = |cur: u64, prev_line: i32| (cur << 1) | self.word_before(prev_line, w) >> 63;
                let forced = (up & !behind(up, line + 1)) | (down & !behind(down, line - 1));
                let mask = if w == (x as usize) >> 6 { u64::MAX << first } else { u64::MAX };
                (!here | forced) & mask
            } else {
                let behind = |cur: u64, next_line: i32| (cur >> 1) | (self.word(next_line, w + 1) << 63);
                let forced = (up & !behind(up, line + 1)) | (down & !behind(down, line - 1));
                let mask = if w == (x as usize) >> 6 { u64::MAX >> (63 - first) } else { u64::MAX };
                (!here | forced) & mask
            };
            if stop != 0 {
                let bit = if d > 0 { stop.trailing_zeros() } else { 63 - stop.leading_zeros() };
                let at = (w as i32) * 64 + bit as i32;
                let blocked = (here >> bit) & 1 == 0;
                // The goal, if it lies on the way, comes first.
                if let Some(g) = goal_x
                    && ((d > 0 && g >= x && g <= at) || (d < 0 && g <= x && g >= at))
                    && (g != at || !blocked)
                {
                    return Some(g);
                }
                return if blocked || at < 0 || at >= self.len { None } else { Some(at) };
            }
            // Off the edge with every cell free on the way: only the goal can stop the scan.
            let off_edge = if d > 0 {
                w += 1;
                w >= self.words
            } else if w == 0 {
                true
            } else {
                w -= 1;
                false
            };
            if off_edge {
                return goal_x.filter(|&g| if d > 0 { g >= x && g < self.len } else { g <= x && g >= 0 });
            }
        }
    }
}
