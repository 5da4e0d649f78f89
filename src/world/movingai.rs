//! Moving AI grid benchmarks (Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG
//! 2012): `.map` files and their `.map.scen` scenarios.
//!
//! A map is `type octile`, `height H`, `width W`, `map`, then H rows of W characters: `.` `G`
//! `S` passable, `@` `O` `T` `W` not. Scenario lines are `bucket map width height start_x
//! start_y goal_x goal_y optimal_length`, with x the column and y the row **from the top**.
//! gridnav's rows count from the bottom (y up), so map row y is gridnav row `H - 1 - y`, and a
//! map cell is 1 m: cell (x, y) has its centre at (x + 0.5, H - y - 0.5) metres.

use crate::error::ParseError;
use crate::grid::{Cell, CellState, GridSpec, OccupancyGrid};
use std::path::Path;

/// One scenario line: a query with its published optimal octile length.
#[derive(Debug, Clone, PartialEq)]
pub struct Query {
    pub bucket: u32,
    pub start: Cell,
    pub goal: Cell,
    /// Octile length without corner cutting, straight moves 1, diagonals sqrt 2.
    pub optimal: f64,
    /// The scenario file's line, for error reports.
    pub line: usize,
}

fn passable(c: u8) -> Option<bool> {
    match c {
        b'.' | b'G' | b'S' => Some(true),
        b'@' | b'O' | b'T' | b'W' => Some(false),
        _ => None,
    }
}

/// Parses a `.map` into an occupancy grid of 1 m cells (obstacles `Occupied`).
pub fn parse_map(text: &str, source_name: &str) -> Result<OccupancyGrid, ParseError> {
    let err = |line: usize, msg: String| ParseError::new(source_name, msg).at_line(line);
    let mut lines = text.lines().enumerate();
    let mut header = |want: &str| -> Result<String, ParseError> {
        let (n, line) = lines
            .next()
            .ok_or_else(|| ParseError::new(source_name, format!("ends before the `{want}` line")))?;
        let mut parts = line.split_whitespace();
        match parts.next() {
            Some(k) if k == want => Ok(parts.collect::<Vec<_>>().join(" ")),
            _ => Err(err(
                n + 1,
                format!("expected `{want}`, found `{}`", line.chars().take(40).collect::<String>()),
            )),
        }
    };
    let kind = header("type")?;
    if kind != "octile" {
        return Err(ParseError::new(
            source_name,
            format!("map type `{kind}` is not supported (only octile)"),
        )
        .at_line(1));
    }
    let number = |v: String, line: usize, what: &str| -> Result<u32, ParseError> {
        v.parse::<u32>().ok().filter(|&n| n > 0).ok_or_else(|| {
            err(line, format!("{what} must be a positive whole number, found `{v}`")).field(what)
        })
    };
    let height = number(header("height")?, 2, "height")?;
    let width = number(header("width")?, 3, "width")?;
    header("map")?;
    let spec = GridSpec::with_size(width, height, 1.0).map_err(|e| err(3, e.to_string()))?;
    let mut grid = OccupancyGrid::filled(spec, CellState::Free);
    for y in 0..height {
        let (n, line) = lines
            .next()
            .ok_or_else(|| err(5 + y as usize, format!("the map has {y} rows, the header says {height}")))?;
        let bytes = line.as_bytes();
        if bytes.len() != width as usize {
            return Err(err(
                n + 1,
                format!("row {y} has {} characters, the header says width {width}", bytes.len()),
            ));
        }
        for (x, &c) in bytes.iter().enumerate() {
            match passable(c) {
                Some(true) => {}
                Some(false) => grid.set(Cell::new(x as u32, height - 1 - y), CellState::Occupied),
                None => {
                    return Err(ParseError::new(
                        source_name,
                        format!("unknown terrain `{}` at column {}", c.escape_ascii(), x + 1),
                    )
                    .at_line(n + 1));
                }
            }
        }
    }
    if let Some((n, extra)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(err(
            n + 1,
            format!("text after the last map row: `{}`", extra.chars().take(40).collect::<String>()),
        ));
    }
    Ok(grid)
}

/// Parses a `.map.scen` for a map of `width` x `height` cells.
pub fn parse_scen(text: &str, source_name: &str, width: u32, height: u32) -> Result<Vec<Query>, ParseError> {
    let mut queries = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let line = raw.trim();
        if line.is_empty() || (n == 0 && line.starts_with("version")) {
            continue;
        }
        let err = |field: &str, msg: String| ParseError::new(source_name, msg).at_line(line_no).field(field);
        let cols: Vec<&str> = line.split('\t').flat_map(|c| c.split(' ')).filter(|c| !c.is_empty()).collect();
        if cols.len() != 9 {
            return Err(ParseError::new(
                source_name,
                format!(
                    "expected 9 columns (bucket map width height sx sy gx gy optimal), found {}",
                    cols.len()
                ),
            )
            .at_line(line_no));
        }
        const NAMES: [&str; 9] =
            ["bucket", "map", "width", "height", "start_x", "start_y", "goal_x", "goal_y", "optimal"];
        let int = |k: usize| {
            cols[k]
                .parse::<u32>()
                .map_err(|_| err(NAMES[k], format!("expected a whole number, found `{}`", cols[k])))
        };
        let (bucket, w, h, sx, sy, gx, gy) = (int(0)?, int(2)?, int(3)?, int(4)?, int(5)?, int(6)?, int(7)?);
        if (w, h) != (width, height) {
            return Err(err(
                "width",
                format!("the scenario is for a {w} x {h} map, the map is {width} x {height}"),
            ));
        }
        for (name, v, limit) in [("start_x", sx, w), ("start_y", sy, h), ("goal_x", gx, w), ("goal_y", gy, h)]
        {
            if v >= limit {
                return Err(err(name, format!("{name} {v} is outside the {w} x {h} map")));
            }
        }
        let optimal = cols[8]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| err("optimal", format!("expected a length >= 0, found `{}`", cols[8])))?;
        queries.push(Query {
            bucket,
            start: Cell::new(sx, h - 1 - sy),
            goal: Cell::new(gx, h - 1 - gy),
            optimal,
            line: line_no,
        });
    }
    Ok(queries)
}

pub fn load_map(path: &Path) -> crate::error::Result<OccupancyGrid> {
    let text = super::utias::read_text(path)?;
    Ok(parse_map(&text, &path.display().to_string())?)
}

/// Loads a `.map.scen` and the `.map` beside it (the same name without `.scen`).
pub fn load_scen(path: &Path) -> crate::error::Result<(OccupancyGrid, Vec<Query>)> {
    let map_path = path.with_extension("");
    let grid = load_map(&map_path)?;
    let text = super::utias::read_text(path)?;
    let queries = parse_scen(&text, &path.display().to_string(), grid.spec().cols(), grid.spec().rows())?;
    Ok((grid, queries))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: &str = "type octile\nheight 2\nwidth 3\nmap\n.@.\n..T\n";

    #[test]
    fn rows_count_from_the_top_in_the_file_and_from_the_bottom_in_the_grid() {
        let g = parse_map(MAP, "m.map").unwrap();
        assert_eq!(g.get(Cell::new(1, 1)), CellState::Occupied, "\n{g}");
        assert_eq!(g.get(Cell::new(2, 0)), CellState::Occupied);
        assert_eq!(g.to_string(), ".#.\n..#\n");
        let q = parse_scen("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.41421356\n", "m.scen", 3, 2).unwrap();
        assert_eq!((q[0].start, q[0].goal), (Cell::new(0, 1), Cell::new(2, 0)));
    }

    #[test]
    fn crlf_line_endings_are_read() {
        assert!(parse_map(&MAP.replace('\n', "\r\n"), "m.map").is_ok());
    }

    #[test]
    fn short_rows_and_bad_terrain_name_their_line() {
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n.@\n...\n", "m.map").unwrap_err();
        assert_eq!(e.line, Some(5), "{e}");
        let e = parse_map("type octile\nheight 1\nwidth 3\nmap\n.x.\n", "m.map").unwrap_err();
        assert!(e.to_string().contains("unknown terrain `x`"), "{e}");
        let e = parse_scen("version 1\n0\tm.map\t3\t2\t5\t0\t2\t1\t2.4\n", "m.scen", 3, 2).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("start_x"), "{e}");
    }
}
