//! The SVG writer: world metres to pixels (y up to y down), one `<g>` per layer.

use super::{Figure, Panel, PathStyle};
use crate::geometry::Point;
use crate::grid::{Bounds, Cell, CellState, OccupancyGrid};
use std::fmt::Write;

const FONT: &str = "DejaVu Sans, Verdana, sans-serif";
const PANEL_HEIGHT_PX: f64 = 640.0;
const SINGLE_PANEL_HEIGHT_PX: f64 = 860.0;
const MAX_WIDTH_PX: f64 = 1800.0;
const LEFT: f64 = 56.0;
const RIGHT: f64 = 16.0;
const GAP: f64 = 28.0;
const TITLE_H: f64 = 40.0;
const LINE_H: f64 = 17.0;
const AXIS_H: f64 = 46.0;

/// What a cell shows, from the true and the known map. Free cells are the background.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shade {
    Free,
    Occupied,
    Inflated,
    UnseenOccupied,
    UnseenInflated,
    Sensed,
    /// Unknown in the map itself (a ROS map's -1).
    Unmapped,
    /// A free cell with a graded cost (1-252), by eighths of the scale.
    Graded(u8),
}

/// The graded costs' colours, low to high (ColorBrewer's YlOrRd, eight classes).
const GRADED: [&str; 8] =
    ["#ffffcc", "#ffeda0", "#fed976", "#feb24c", "#fd8d3c", "#fc4e2a", "#e31a1c", "#b10026"];

/// The eighth of the graded scale a cost falls in.
fn grade(cost: u8) -> u8 {
    ((cost.max(1) as u32 - 1) * GRADED.len() as u32 / crate::grid::cost::MAX_GRADED as u32) as u8
}

impl Shade {
    fn at(panel: &Panel, cell: Cell) -> Shade {
        let truth = panel.truth.get(cell);
        let graded = panel.truth.cost(cell);
        if truth == CellState::Free && graded > 0 {
            return Shade::Graded(grade(graded));
        }
        Shade::of(truth, panel.known.as_ref().map(|g| g.get(cell)))
    }

    fn of(truth: CellState, known: Option<CellState>) -> Shade {
        let seen = known.is_none_or(|k| k != CellState::Unknown);
        match (truth, seen) {
            (CellState::Occupied, true) => Shade::Occupied,
            (CellState::Inflated, true) => Shade::Inflated,
            (CellState::Occupied, false) => Shade::UnseenOccupied,
            (CellState::Inflated, false) => Shade::UnseenInflated,
            (CellState::Unmapped, _) => Shade::Unmapped,
            (_, true) if known.is_some() => Shade::Sensed,
            _ => Shade::Free,
        }
    }

    fn colour(self) -> &'static str {
        match self {
            Shade::Free => "#ffffff",
            Shade::Occupied => "#3a3a3a",
            Shade::Inflated => "#9e9e9e",
            Shade::UnseenOccupied => "#e7a3a3",
            Shade::UnseenInflated => "#f6d8d8",
            Shade::Sensed => "#e4f0fa",
            Shade::Unmapped => "#d9cca3",
            Shade::Graded(g) => GRADED[g as usize],
        }
    }

    fn label(self) -> &'static str {
        match self {
            Shade::Free => "free cell",
            Shade::Occupied => "occupied cell (holds a landmark)",
            Shade::Inflated => "inflated cell",
            Shade::UnseenOccupied => "occupied, never sensed",
            Shade::UnseenInflated => "inflated, never sensed",
            Shade::Sensed => "sensed free cell",
            Shade::Unmapped => "unknown in the map",
            Shade::Graded(_) => "graded cost",
        }
    }

    /// Which shade a block of cells drawn as one shows: walls win, so thin ones stay visible.
    fn rank(self) -> u8 {
        match self {
            Shade::Free => 0,
            Shade::Sensed => 1,
            Shade::Graded(g) => 2 + g,
            Shade::Unmapped => 10,
            Shade::UnseenInflated => 11,
            Shade::Inflated => 12,
            Shade::UnseenOccupied => 13,
            Shade::Occupied => 14,
        }
    }
}

/// The most pixels a single panel's long side may grow to for a map of many small cells: about
/// 2000 PNG pixels.
const MAX_PANEL_PX: f64 = 1333.0;

fn path_colour(style: PathStyle) -> &'static str {
    match style {
        PathStyle::Planned | PathStyle::FirstPlan => "#1f5fbf",
        PathStyle::Traversed => "#ff7f0e",
        PathStyle::Other => "#8e44ad",
    }
}

/// A generous estimate of a line's width in DejaVu Sans (bold or not), to size the canvas.
fn text_width(s: &str, font_px: f64) -> f64 {
    s.chars().count() as f64 * font_px * 0.64
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// A panel's placement: its plot area's top-left corner in pixels and the scale.
struct Frame {
    x0: f64,
    y0: f64,
    scale: f64,
    xmin: f64,
    ymax: f64,
    /// The part of the world shown.
    view: Bounds,
}

impl Frame {
    fn px(&self, p: Point) -> (f64, f64) {
        (self.x0 + (p.x - self.xmin) * self.scale, self.y0 + (self.ymax - p.y) * self.scale)
    }
}

/// The pixel box that what has been drawn covers, strokes included.
struct Ink {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Default for Ink {
    fn default() -> Self {
        Ink { x0: f64::INFINITY, y0: f64::INFINITY, x1: f64::NEG_INFINITY, y1: f64::NEG_INFINITY }
    }
}

impl Ink {
    /// A point drawn `r` pixels wide each way (a dot's radius, half a stroke).
    fn add(&mut self, x: f64, y: f64, r: f64) {
        self.x0 = self.x0.min(x - r);
        self.y0 = self.y0.min(y - r);
        self.x1 = self.x1.max(x + r);
        self.y1 = self.y1.max(y + r);
    }

    fn within(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> bool {
        self.x0 >= x0 && self.y0 >= y0 && self.x1 <= x1 && self.y1 <= y1
    }
}

/// A tick step (1, 2 or 5 times a power of ten) at least `min_px` apart.
fn tick_step(scale: f64, min_px: f64) -> f64 {
    let mut step = 10f64.powf((min_px / scale).log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if step * m * scale >= min_px {
            step *= m;
            break;
        }
    }
    step
}

fn fmt_tick(v: f64, step: f64) -> String {
    let digits = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let s = format!("{v:.digits$}");
    if s == "-0" { "0".into() } else { s }
}

pub(super) fn render(fig: &Figure) -> String {
    let widths: Vec<f64> = fig.panels.iter().map(|p| p.area().width()).collect();
    let heights: Vec<f64> = fig.panels.iter().map(|p| p.area().height()).collect();
    let max_h = heights.iter().cloned().fold(0.0, f64::max).max(1e-9);
    let sum_w: f64 = widths.iter().sum::<f64>().max(1e-9);
    let scale = fig.scale.unwrap_or_else(|| {
        let fit_w = (MAX_WIDTH_PX - fig.panels.len() as f64 * (LEFT + RIGHT + GAP)) / sum_w;
        let tall = if fig.panels.len() == 1 { SINGLE_PANEL_HEIGHT_PX } else { PANEL_HEIGHT_PX };
        let fit = (tall / max_h).min(fit_w);
        // A single map of cells smaller than a pixel grows, within the pixel budget.
        let cell = fig.panels.iter().map(|p| p.truth.spec().cell_m()).fold(f64::INFINITY, f64::min);
        if fig.panels.len() == 1 && cell * fit < 1.0 {
            fit.max((MAX_PANEL_PX / max_h.max(sum_w)).min(1.0 / cell))
        } else {
            fit
        }
    });
    let title_lines = fig.panels.iter().map(|p| p.title.lines().count()).max().unwrap_or(0) as f64;
    let plot_top = TITLE_H + title_lines * LINE_H + 8.0;
    let mut x = 0.0;
    let mut frames = Vec::new();
    for (panel, w) in fig.panels.iter().zip(&widths) {
        let b = panel.area();
        let plot = LEFT + w * scale + RIGHT;
        let title = panel.title.lines().map(|l| text_width(l, 13.0)).fold(0.0, f64::max) + 16.0;
        let slot = plot.max(title);
        let x0 = x + (slot - plot) / 2.0 + LEFT;
        frames.push(Frame { x0, y0: plot_top, scale, xmin: b.xmin, ymax: b.ymax, view: b });
        x += slot + GAP;
    }
    let mut width = (x - GAP).max(text_width(&fig.title, 19.0) + 30.0);
    if let Some(c) = &fig.caption {
        width = width.max(text_width(c, 12.0) + 24.0);
    }
    let width = width.max(360.0).ceil();
    let legend = legend_entries(fig);
    let legend_top = plot_top + max_h * scale + AXIS_H;
    let legend_at = legend_layout(&legend, width);
    let legend_rows = legend_at.last().map_or(0.0, |&(_, row)| row as f64 + 1.0);
    let graded = fig.panels.iter().any(|p| p.truth.has_graded_costs());
    let bar_top = legend_top + legend_rows * 22.0 + 6.0;
    let caption_top = bar_top + if graded { COLOUR_BAR_H } else { 0.0 };
    let height = (caption_top + if fig.caption.is_some() { 22.0 } else { 0.0 }).ceil();

    let mut s = String::with_capacity(64 * 1024);
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="{FONT}">"#
    );
    let _ = write!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="26" font-size="19" font-weight="bold" text-anchor="middle">{}</text>"#,
        width / 2.0,
        esc(&fig.title)
    );
    for (id, (panel, frame)) in fig.panels.iter().zip(&frames).enumerate() {
        draw_panel(&mut s, panel, frame, id);
    }
    draw_legend(&mut s, &legend, &legend_at, legend_top);
    if graded {
        colour_bar(&mut s, bar_top);
    }
    if let Some(caption) = &fig.caption {
        let _ = write!(
            s,
            r##"<text x="10" y="{:.1}" font-size="12" fill="#444">{}</text>"##,
            caption_top + 12.0,
            esc(caption)
        );
    }
    s.push_str("</svg>\n");
    s
}

fn draw_panel(s: &mut String, panel: &Panel, f: &Frame, id: usize) {
    let spec = *panel.truth.spec();
    let b = f.view;
    let (w, h) = (b.width() * f.scale, b.height() * f.scale);
    let cell_px = spec.cell_m() * f.scale;
    for (k, line) in panel.title.lines().enumerate() {
        let weight = if k == 0 { r#" font-weight="bold""# } else { "" };
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="13"{weight} text-anchor="middle">{}</text>"#,
            f.x0 + w / 2.0,
            f.y0 - 10.0 - (panel.title.lines().count() - 1 - k) as f64 * LINE_H,
            esc(line)
        );
    }
    // What the plot area holds is drawn apart and clipped to the area only where some of it
    // falls outside: a clipped group costs resvg a layer and a mask of its own, which made a
    // figure 3-8 x slower to rasterise.
    let mut body = String::with_capacity(16 * 1024);
    let mut ink = Ink::default();
    // A turned map (a ROS origin's yaw) is drawn in its own frame and rotated into the world.
    let (ox, oy) = f.px(spec.origin());
    let turn = if spec.yaw() != 0.0 {
        // Its cells are drawn whole, and the clip trims them.
        let b = spec.world_bounds();
        for (x, y) in [f.px(Point::new(b.xmin, b.ymin)), f.px(Point::new(b.xmax, b.ymax))] {
            ink.add(x, y, 0.0);
        }
        format!(r#" transform="rotate({:.6} {ox:.2} {oy:.2})""#, -spec.yaw().to_degrees())
    } else {
        String::new()
    };
    let _ = write!(body, "<g{turn}>");
    draw_cells(&mut body, panel, f);
    if panel.grid_lines.unwrap_or(cell_px >= 4.0) {
        grid_lines(&mut body, &mut ink, &panel.truth, f, Lines::Grid);
    }
    body.push_str("</g>");
    if let Some(overlay) = &panel.overlay {
        overlay_cells(&mut body, &mut ink, overlay, f);
    }
    for p in &panel.paths {
        draw_path(&mut body, &mut ink, p, f);
    }
    for t in &panel.trajectories {
        draw_trajectory(&mut body, &mut ink, t, f, cell_px);
    }
    for e in &panel.ellipses {
        draw_ellipses(&mut body, &mut ink, e, f);
    }
    // Markers wholly outside a zoomed view are left out; the others are drawn whole, outside
    // the clip (a start at the plot's edge showed half a dot).
    let shown = |x: f64, y: f64, r: f64| x + r > f.x0 && x - r < f.x0 + w && y + r > f.y0 && y - r < f.y0 + h;
    let mut markers = String::new();
    // Where cells are smaller than the dot (the 0.1 m grids), the dot shrinks to a third of a
    // cell and loses its halo, so that the occupied cell holding the landmark shows around it:
    // at full size it hid the cell, and the legend's "occupied cell" had nothing to point at.
    let (reach, dot) = if cell_px >= 10.0 {
        (3.6, r##"r="3.2" fill="#d62728" stroke="#ffffff" stroke-width="0.8""##.to_string())
    } else {
        let r = (cell_px / 3.0).max(1.2);
        (r, format!(r##"r="{r:.2}" fill="#d62728""##))
    };
    for &l in &panel.landmarks {
        let (x, y) = f.px(l);
        if !shown(x, y, reach) {
            continue;
        }
        let _ = write!(markers, r##"<circle cx="{x:.2}" cy="{y:.2}" {dot}/>"##);
    }
    if let Some((x, y)) = panel.start.map(|p| f.px(p)).filter(|&(x, y)| shown(x, y, 7.25)) {
        let _ = write!(
            markers,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="6.5" fill="#2ca02c" stroke="#ffffff" stroke-width="1.5"/>"##
        );
    }
    if let Some((x, y)) = panel.goal.map(|p| f.px(p)).filter(|&(x, y)| shown(x, y, 9.1)) {
        let _ = write!(
            markers,
            r##"<polygon points="{}" fill="#e6007e" stroke="#ffffff" stroke-width="1.2"/>"##,
            star(x, y, 8.5)
        );
    }
    // Ink under the frame's own stroke (1.2 px wide) needs no clip either.
    if ink.within(f.x0 - 0.6, f.y0 - 0.6, f.x0 + w + 0.6, f.y0 + h + 0.6) {
        s.push_str(&body);
    } else {
        let _ = write!(
            s,
            r#"<defs><clipPath id="plot{id}"><rect x="{:.2}" y="{:.2}" width="{w:.2}" height="{h:.2}"/></clipPath></defs><g clip-path="url(#plot{id})">"#,
            f.x0, f.y0
        );
        s.push_str(&body);
        s.push_str("</g>");
    }
    s.push_str(&markers);
    // The frame and the axes, outside the clip.
    let _ = write!(
        s,
        r##"<rect x="{:.2}" y="{:.2}" width="{w:.2}" height="{h:.2}" fill="none" stroke="#222" stroke-width="1.2"/>"##,
        f.x0, f.y0
    );
    axes(s, f);
}

/// Cells in the grid's own frame: one subpath per run of equal shade along a row, one path per
/// shade. Cells smaller than a PNG pixel are drawn in square blocks of the shade that ranks
/// highest among them, so that walls one cell thick still show.
fn draw_cells(s: &mut String, panel: &Panel, f: &Frame) {
    let spec = *panel.truth.spec();
    let full = spec.bounds();
    let r = spec.cell_m();
    let png_px = r * f.scale * super::PNG_SCALE as f64;
    let k = if png_px >= 1.0 { 1 } else { (1.0 / png_px).ceil() as u32 };
    let shade_at = |c: u32, row: u32| {
        let cell = Cell::new(c, row);
        Shade::at(panel, cell)
    };
    let block = |bc: u32, br: u32| {
        let mut best = Shade::Free;
        for row in br * k..((br + 1) * k).min(spec.rows()) {
            for col in bc * k..((bc + 1) * k).min(spec.cols()) {
                let sh = shade_at(col, row);
                if sh.rank() > best.rank() {
                    best = sh;
                }
            }
        }
        best
    };
    let (bcols, brows) = (spec.cols().div_ceil(k), spec.rows().div_ceil(k));
    let view_px = (spec.yaw() == 0.0).then(|| {
        let (l, t) = f.px(Point::new(f.view.xmin, f.view.ymax));
        let (r, b) = f.px(Point::new(f.view.xmax, f.view.ymin));
        (l, t, r, b)
    });
    let mut paths: Vec<(Shade, String)> = Vec::new();
    let mut row_shades = Vec::with_capacity(bcols as usize);
    for br in 0..brows {
        row_shades.clear();
        row_shades.extend((0..bcols).map(|bc| block(bc, br)));
        let mut bc = 0;
        while bc < bcols {
            let shade = row_shades[bc as usize];
            let mut end = bc + 1;
            while end < bcols && row_shades[end as usize] == shade {
                end += 1;
            }
            if shade != Shade::Free {
                let col_end = (end * k).min(spec.cols());
                let row_top = ((br + 1) * k).min(spec.rows());
                // Absolute corners, so that neighbouring runs share their edges to the digit and no
                // seam shows between them.
                let (x0, y0) =
                    f.px(Point::new(full.xmin + (bc * k) as f64 * r, full.ymin + row_top as f64 * r));
                let (x1, y1) =
                    f.px(Point::new(full.xmin + col_end as f64 * r, full.ymin + (br * k) as f64 * r));
                // An unturned grid is cut to the view here, so that it needs no clip.
                let (x0, y0, x1, y1) = match view_px {
                    Some((l, t, r, b)) => (x0.max(l), y0.max(t), x1.min(r), y1.min(b)),
                    None => (x0, y0, x1, y1),
                };
                if x1 <= x0 || y1 <= y0 {
                    bc = end;
                    continue;
                }
                let d = match paths.iter_mut().find(|(sh, _)| *sh == shade) {
                    Some((_, d)) => d,
                    None => {
                        paths.push((shade, String::new()));
                        &mut paths.last_mut().expect("just pushed").1
                    }
                };
                let _ = write!(d, "M{x0:.2} {y0:.2}H{x1:.2}V{y1:.2}H{x0:.2}z");
            }
            bc = end;
        }
    }
    paths.sort_by_key(|(sh, _)| sh.rank());
    s.push_str(r#"<g shape-rendering="crispEdges">"#);
    for (shade, d) in paths {
        let _ = write!(s, r#"<path d="{d}" fill="{}"/>"#, shade.colour());
    }
    s.push_str("</g>");
}

/// Which lines [`grid_lines`] draws.
enum Lines<'a> {
    /// A map's own: light grey, one PNG pixel wide on PNG pixel centres without anti-aliasing
    /// (a turned map's: 0.6 px, anti-aliased). A fine grid's lines are most of what a figure's
    /// PNG costs to rasterise, and anti-aliased lines thinner than a pixel take tiny-skia's
    /// slowest path, two pixels a row each (the Q7 figure: 470 M instructions, 270 M crisp).
    Grid,
    /// A second grid's over the first: dashed, in this colour.
    Overlay(&'a str),
}

fn grid_lines(s: &mut String, ink: &mut Ink, grid: &OccupancyGrid, f: &Frame, lines: Lines) {
    let spec = grid.spec();
    let b = spec.bounds();
    // A turned grid's lines are drawn whole in its own frame; the plot's clip trims them.
    let v = if spec.yaw() == 0.0 { f.view } else { b };
    let scale = super::PNG_SCALE as f64;
    let crisp = matches!(lines, Lines::Grid) && spec.yaw() == 0.0;
    let (colour, width, extra) = match lines {
        // Lighter than the anti-aliased lines: centred on a pixel, those cover 0.9 of it. The
        // width is 1.00005 PNG pixels, and only the pixel centre on the line lies within it.
        Lines::Grid if crisp => ("#cacaca", 0.6667, r#" shape-rendering="crispEdges""#),
        Lines::Grid => ("#c4c4c4", 0.6, ""),
        Lines::Overlay(colour) => (colour, 0.8, r#" stroke-dasharray="3 3" stroke-opacity="0.6""#),
    };
    let on_pixel = |t: f64| if crisp { ((t * scale).floor() + 0.5) / scale } else { t };
    let eps = spec.cell_m() * 1e-6;
    // Lines on the view's edge lie under the frame; moved onto a pixel centre, they could stick
    // out beyond it and cost the plot a clip.
    let under_frame = |t: f64, lo: f64, hi: f64| (t - lo).abs() <= eps || (t - hi).abs() <= eps;
    let mut d = String::new();
    for col in 0..=spec.cols() {
        let x = b.xmin + col as f64 * spec.cell_m();
        if x < v.xmin - eps || x > v.xmax + eps || crisp && under_frame(x, v.xmin, v.xmax) {
            continue;
        }
        let (x0, y0) = f.px(Point::new(x, v.ymax));
        let (_, y1) = f.px(Point::new(x, v.ymin));
        let x0 = on_pixel(x0);
        ink.add(x0, y0, width / 2.0);
        ink.add(x0, y1, width / 2.0);
        let _ = write!(d, "M{x0:.2} {y0:.2}V{y1:.2}");
    }
    for row in 0..=spec.rows() {
        let y = b.ymin + row as f64 * spec.cell_m();
        if y < v.ymin - eps || y > v.ymax + eps || crisp && under_frame(y, v.ymin, v.ymax) {
            continue;
        }
        let (x0, y0) = f.px(Point::new(v.xmin, y));
        let (x1, _) = f.px(Point::new(v.xmax, y));
        let y0 = on_pixel(y0);
        ink.add(x0, y0, width / 2.0);
        ink.add(x1, y0, width / 2.0);
        let _ = write!(d, "M{x0:.2} {y0:.2}H{x1:.2}");
    }
    let _ = write!(s, r#"<path d="{d}" stroke="{colour}" stroke-width="{width}" fill="none"{extra}/>"#);
}

/// A second grid over the first: its lines dashed and its obstacle cells outlined. The outlines
/// are drawn as filled rings cut to the plot area, which then needs no clip for them.
fn overlay_cells(s: &mut String, ink: &mut Ink, grid: &OccupancyGrid, f: &Frame) {
    let colour = path_colour(PathStyle::Other);
    grid_lines(s, ink, grid, f, Lines::Overlay(colour));
    let spec = grid.spec();
    let half = spec.cell_m() * f.scale / 2.0;
    // The outline's half width, in and out of the cell.
    const EDGE: f64 = 1.0;
    let (plot_x0, plot_y0) = f.px(Point::new(f.view.xmin, f.view.ymax));
    let (plot_x1, plot_y1) = f.px(Point::new(f.view.xmax, f.view.ymin));
    let cut = |x0: f64, y0: f64, x1: f64, y1: f64| {
        let (x0, y0, x1, y1) = (x0.max(plot_x0), y0.max(plot_y0), x1.min(plot_x1), y1.min(plot_y1));
        (x1 > x0 && y1 > y0).then_some((x0, y0, x1, y1))
    };
    let (mut fill, mut ring) = (String::new(), String::new());
    for (cell, state) in grid.iter() {
        if !state.is_obstacle() {
            continue;
        }
        let (x, y) = f.px(spec.cell_to_world(cell));
        let Some(outer) = cut(x - half - EDGE, y - half - EDGE, x + half + EDGE, y + half + EDGE) else {
            continue;
        };
        ink.add(outer.0, outer.1, 0.0);
        ink.add(outer.2, outer.3, 0.0);
        // Clockwise outside, counter-clockwise inside: rings of neighbouring cells overlap
        // where they meet, and under the nonzero rule what two rings cover stays filled.
        let _ = write!(ring, "M{:.2} {:.2}H{:.2}V{:.2}H{:.2}z", outer.0, outer.1, outer.2, outer.3, outer.0);
        if let Some((x0, y0, x1, y1)) = cut(x - half, y - half, x + half, y + half) {
            let _ = write!(fill, "M{x0:.2} {y0:.2}H{x1:.2}V{y1:.2}H{x0:.2}z");
        }
        if half > EDGE
            && let Some((x0, y0, x1, y1)) =
                cut(x - half + EDGE, y - half + EDGE, x + half - EDGE, y + half - EDGE)
        {
            let _ = write!(ring, "M{x0:.2} {y0:.2}V{y1:.2}H{x1:.2}V{y0:.2}z");
        }
    }
    if !ring.is_empty() {
        let _ = write!(
            s,
            r#"<path d="{fill}" fill="{colour}" fill-opacity="0.12"/><path d="{ring}" fill="{colour}"/>"#
        );
    }
}

fn axes(s: &mut String, f: &Frame) {
    let b = f.view;
    let step = tick_step(f.scale, 34.0);
    let mut v = (b.xmin / step).ceil() * step;
    while v <= b.xmax + step * 1e-9 {
        let (x, y) = f.px(Point::new(v, b.ymin));
        let _ = write!(
            s,
            r##"<path d="M{x:.2} {y:.2}v5" stroke="#222"/><text x="{x:.2}" y="{:.2}" font-size="11" text-anchor="middle">{}</text>"##,
            y + 17.0,
            fmt_tick(v, step)
        );
        v += step;
    }
    let mut v = (b.ymin / step).ceil() * step;
    while v <= b.ymax + step * 1e-9 {
        let (x, y) = f.px(Point::new(b.xmin, v));
        let _ = write!(
            s,
            r##"<path d="M{x:.2} {y:.2}h-5" stroke="#222"/><text x="{:.2}" y="{:.2}" font-size="11" text-anchor="end">{}</text>"##,
            x - 7.0,
            y + 4.0,
            fmt_tick(v, step)
        );
        v += step;
    }
    let (cx, bottom) = f.px(Point::new((b.xmin + b.xmax) / 2.0, b.ymin));
    let _ = write!(
        s,
        r#"<text x="{cx:.2}" y="{:.2}" font-size="12" text-anchor="middle">x [m]</text>"#,
        bottom + 34.0
    );
    let (left, cy) = f.px(Point::new(b.xmin, (b.ymin + b.ymax) / 2.0));
    let lx = left - 42.0;
    let _ = write!(
        s,
        r#"<text x="{lx:.2}" y="{cy:.2}" font-size="12" text-anchor="middle" transform="rotate(-90 {lx:.2} {cy:.2})">y [m]</text>"#
    );
}

fn draw_path(s: &mut String, ink: &mut Ink, p: &super::PathLayer, f: &Frame) {
    if p.points.is_empty() {
        return;
    }
    let colour = path_colour(p.style);
    let pts: Vec<String> = p
        .points
        .iter()
        .map(|&q| {
            let (x, y) = f.px(q);
            format!("{x:.2},{y:.2}")
        })
        .collect();
    let (width, dash) = match p.style {
        PathStyle::FirstPlan => (1.6, r#" stroke-dasharray="6 4""#),
        _ => (2.6, ""),
    };
    for &q in &p.points {
        let (x, y) = f.px(q);
        ink.add(x, y, 2.4f64.max(width / 2.0));
    }
    let _ = write!(
        s,
        r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="{width}" stroke-linejoin="round" stroke-linecap="round"{dash}/>"#,
        pts.join(" ")
    );
    // A dot per waypoint, where waypoints stand apart (a path over thousands of small cells is
    // a line).
    let spacing = p.points.windows(2).map(|w| w[0].distance(w[1])).fold(f64::INFINITY, f64::min) * f.scale;
    if p.style != PathStyle::FirstPlan && (spacing >= 5.0 || p.points.len() < 2) {
        for &q in &p.points {
            let (x, y) = f.px(q);
            let _ = write!(s, r#"<circle cx="{x:.2}" cy="{y:.2}" r="2.4" fill="{colour}"/>"#);
        }
    }
}

/// A drive: a dot and a heading tick at every step, and a full arrow wherever the robot has
/// moved far enough since the last one for the arrows not to overlap. The dots, the arrows'
/// shafts, their heads and the ticks are one path each: as thousands of elements (2,406 dots in
/// Q8), parsing and filling them one by one took 7 % of rasterising the figures.
fn draw_ellipses(s: &mut String, ink: &mut Ink, e: &super::EllipseLayer, f: &Frame) {
    let _ = write!(s, r#"<g fill="none" stroke="{}" stroke-width="1.2">"#, e.colour);
    for &(centre, cov) in &e.ellipses {
        let (x, y) = f.px(centre);
        let (a, b, angle) = super::EllipseLayer::axes(cov);
        // At least a pixel and a half across, so that a tight estimate still shows.
        let (rx, ry) = ((a * f.scale).max(1.5), (b * f.scale).max(1.5));
        ink.add(x, y, rx.max(ry) + 0.6);
        let _ = write!(
            s,
            r#"<ellipse cx="{x:.2}" cy="{y:.2}" rx="{rx:.2}" ry="{ry:.2}" transform="rotate({:.2} {x:.2} {y:.2})"/>"#,
            -angle.to_degrees()
        );
    }
    s.push_str("</g>");
}

fn draw_trajectory(s: &mut String, ink: &mut Ink, t: &super::TrajectoryLayer, f: &Frame, cell_px: f64) {
    let len = (cell_px * 0.8).clamp(10.0, 18.0);
    let px: Vec<(f64, f64)> = t.poses.iter().map(|&(p, _)| f.px(p)).collect();
    let line: Vec<String> = px.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
    let _ = write!(
        s,
        r#"<g stroke="{c}" fill="{c}"><polyline points="{}" fill="none" stroke-width="1.1" stroke-opacity="0.7"/>"#,
        line.join(" "),
        c = t.colour
    );
    let (mut dots, mut shafts, mut heads, mut ticks) =
        (String::new(), String::new(), String::new(), String::new());
    let mut last_arrow: Option<(f64, f64)> = None;
    const DOT: f64 = 1.3;
    for (&(_, theta), &(x, y)) in t.poses.iter().zip(&px) {
        let (ux, uy) = (theta.cos(), -theta.sin());
        let _ = write!(ticks, "M{x:.2} {y:.2}l{:.2} {:.2}", ux * len * 0.55, uy * len * 0.55);
        ink.add(x, y, DOT);
        ink.add(x + ux * len * 0.55, y + uy * len * 0.55, 0.3);
        // A circle as two half arcs from its left end.
        let _ = write!(
            dots,
            "M{:.2} {y:.2}a{DOT} {DOT} 0 1 0 {:.1} 0a{DOT} {DOT} 0 1 0 {:.1} 0z",
            x - DOT,
            2.0 * DOT,
            -2.0 * DOT
        );
        let far = last_arrow.is_none_or(|(ax, ay)| (x - ax).hypot(y - ay) >= 1.4 * len);
        if far {
            last_arrow = Some((x, y));
            let (tx, ty) = (x + ux * len, y + uy * len);
            let head = len * 0.4;
            let (lx, ly) = (tx - head * (ux * 0.87 - uy * 0.5), ty - head * (uy * 0.87 + ux * 0.5));
            let (rx, ry) = (tx - head * (ux * 0.87 + uy * 0.5), ty - head * (uy * 0.87 - ux * 0.5));
            ink.add(tx, ty, 0.7);
            ink.add(lx, ly, 0.0);
            ink.add(rx, ry, 0.0);
            let _ = write!(shafts, "M{x:.2} {y:.2}L{tx:.2} {ty:.2}");
            let _ = write!(heads, "M{tx:.2} {ty:.2}L{lx:.2} {ly:.2}L{rx:.2} {ry:.2}z");
        }
    }
    let _ = write!(
        s,
        r#"<path d="{dots}" stroke="none"/><path d="{shafts}" stroke-width="1.4" fill="none"/><path d="{heads}" stroke="none"/><path d="{ticks}" stroke-width="0.6" fill="none"/></g>"#
    );
}

fn star(x: f64, y: f64, r: f64) -> String {
    (0..10)
        .map(|k| {
            let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
            let rr = if k % 2 == 0 { r } else { r * 0.45 };
            format!("{:.2},{:.2}", x + rr * a.cos(), y + rr * a.sin())
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A legend entry: what its swatch looks like, and its label.
enum Swatch {
    Cell(Shade),
    Path(PathStyle),
    Trajectory(&'static str),
    Ellipse(&'static str),
    Landmark,
    Start,
    Goal,
    Overlay,
}

/// Height of the colour bar of graded costs, under the legend.
const COLOUR_BAR_H: f64 = 46.0;

/// The graded costs' colours as a bar, with the scale's numbers.
fn colour_bar(s: &mut String, top: f64) {
    let (x0, w, h) = (16.0, 36.0, 12.0);
    let _ = write!(
        s,
        r#"<text x="{x0}" y="{:.1}" font-size="12">cell cost (Nav2's scale; 253 inscribed, 254 lethal, 255 unknown)</text>"#,
        top + 11.0
    );
    for (k, colour) in GRADED.iter().enumerate() {
        let _ = write!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="{w}" height="{h}" fill="{colour}" stroke="#777" stroke-width="0.4"/>"##,
            x0 + k as f64 * w,
            top + 16.0
        );
    }
    for (k, label) in [(0, "1"), (4, "127"), (8, "252")] {
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">{label}</text>"#,
            x0 + k as f64 * w,
            top + 16.0 + h + 12.0
        );
    }
}

fn legend_entries(fig: &Figure) -> Vec<(Swatch, String)> {
    let mut shades = Vec::new();
    let mut out = Vec::new();
    for panel in &fig.panels {
        for i in 0..panel.truth.spec().len() {
            let shade = Shade::at(panel, panel.truth.spec().cell(i));
            if shade != Shade::Free && !shades.contains(&shade) {
                shades.push(shade);
            }
        }
    }
    let order = [
        Shade::Occupied,
        Shade::Inflated,
        Shade::UnseenOccupied,
        Shade::UnseenInflated,
        Shade::Sensed,
        Shade::Unmapped,
    ];
    let landmarks = fig.panels.iter().any(|p| !p.landmarks.is_empty());
    let zone = fig.panels.iter().find_map(|p| p.zone_label.clone());
    for shade in order.into_iter().filter(|s| shades.contains(s)) {
        let label = match shade {
            Shade::Occupied if !landmarks => "occupied cell".to_string(),
            Shade::Inflated => zone.clone().unwrap_or_else(|| shade.label().to_string()),
            Shade::UnseenInflated => {
                zone.as_ref().map_or_else(|| shade.label().to_string(), |z| format!("{z}, never sensed"))
            }
            _ => shade.label().to_string(),
        };
        out.push((Swatch::Cell(shade), label));
    }
    let mut seen_labels: Vec<String> = Vec::new();
    for panel in &fig.panels {
        if panel.overlay.is_some() && !seen_labels.iter().any(|l| l == "overlay") {
            seen_labels.push("overlay".into());
            out.push((Swatch::Overlay, "coarse grid: cells and occupied cells".into()));
        }
        for p in &panel.paths {
            if !seen_labels.contains(&p.label) {
                seen_labels.push(p.label.clone());
                out.push((Swatch::Path(p.style), p.label.clone()));
            }
        }
        for t in &panel.trajectories {
            if !seen_labels.contains(&t.label) {
                seen_labels.push(t.label.clone());
                out.push((Swatch::Trajectory(t.colour), t.label.clone()));
            }
        }
        for e in &panel.ellipses {
            if !seen_labels.contains(&e.label) {
                seen_labels.push(e.label.clone());
                out.push((Swatch::Ellipse(e.colour), e.label.clone()));
            }
        }
    }
    if fig.panels.iter().any(|p| !p.landmarks.is_empty()) {
        out.push((Swatch::Landmark, "landmark".into()));
    }
    if fig.panels.iter().any(|p| p.start.is_some()) {
        out.push((Swatch::Start, "start".into()));
        out.push((Swatch::Goal, "goal".into()));
    }
    out
}

/// Legend entries flow left to right in columns of a common width, wrapping to new rows.
fn legend_layout(entries: &[(Swatch, String)], width: f64) -> Vec<(f64, usize)> {
    let column = entries.iter().map(|(_, l)| 30.0 + text_width(l, 12.0) * 0.9 + 18.0).fold(120.0, f64::max);
    let per_row = ((width - 16.0) / column).floor().max(1.0) as usize;
    (0..entries.len()).map(|k| (16.0 + (k % per_row) as f64 * column, k / per_row)).collect()
}

fn draw_legend(s: &mut String, entries: &[(Swatch, String)], at: &[(f64, usize)], top: f64) {
    for ((swatch, label), &(x, row)) in entries.iter().zip(at) {
        let y = top + row as f64 * 22.0;
        let (cx, cy) = (x + 11.0, y + 8.0);
        match swatch {
            Swatch::Cell(shade) => {
                let _ = write!(
                    s,
                    r##"<rect x="{x}" y="{y}" width="22" height="16" fill="{}" stroke="#777" stroke-width="0.6"/>"##,
                    shade.colour()
                );
            }
            Swatch::Path(style) => {
                let dash = if *style == PathStyle::FirstPlan { r#" stroke-dasharray="6 4""# } else { "" };
                let _ = write!(
                    s,
                    r#"<path d="M{x} {cy}h22" stroke="{}" stroke-width="2.6"{dash}/>"#,
                    path_colour(*style)
                );
            }
            Swatch::Ellipse(c) => {
                let _ = write!(
                    s,
                    r#"<ellipse cx="{:.1}" cy="{cy}" rx="9" ry="4.5" fill="none" stroke="{c}" stroke-width="1.2" transform="rotate(-25 {:.1} {cy})"/>"#,
                    x + 11.0,
                    x + 11.0
                );
            }
            Swatch::Trajectory(c) => {
                let _ = write!(
                    s,
                    r#"<g fill="{c}" stroke="{c}"><circle cx="{x1}" cy="{cy}" r="1.8"/><path d="M{x1} {cy}h12" stroke-width="1"/><polygon points="{t},{cy} {b},{u} {b},{l}"/></g>"#,
                    x1 = x + 3.0,
                    t = x + 19.0,
                    b = x + 13.0,
                    u = cy - 3.5,
                    l = cy + 3.5
                );
            }
            Swatch::Landmark => {
                let _ = write!(s, r##"<circle cx="{cx}" cy="{cy}" r="3.2" fill="#d62728"/>"##);
            }
            Swatch::Start => {
                let _ = write!(s, r##"<circle cx="{cx}" cy="{cy}" r="6.5" fill="#2ca02c"/>"##);
            }
            Swatch::Goal => {
                let _ = write!(s, r##"<polygon points="{}" fill="#e6007e"/>"##, star(cx, cy, 8.5));
            }
            Swatch::Overlay => {
                let c = path_colour(PathStyle::Other);
                let _ = write!(
                    s,
                    r#"<rect x="{x}" y="{y}" width="22" height="16" fill="{c}" fill-opacity="0.12" stroke="{c}" stroke-width="2"/>"#
                );
            }
        }
        let _ = write!(s, r#"<text x="{}" y="{}" font-size="12">{}</text>"#, x + 30.0, y + 12.5, esc(label));
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Figure, Panel, PathStyle};
    use crate::geometry::Point;
    use crate::grid::{Bounds, Cell, CellState, GridSpec, OccupancyGrid};

    fn grid() -> OccupancyGrid {
        let spec = GridSpec::new(Bounds::new(0.0, 10.0, 0.0, 10.0).unwrap(), 1.0).unwrap();
        let mut g = OccupancyGrid::filled(spec, CellState::Free);
        for c in [Cell::new(0, 0), Cell::new(9, 9), Cell::new(5, 5)] {
            g.set(c, CellState::Occupied);
        }
        g
    }

    /// The numbers of every `<path d=...>` of cells, as (x, y) pairs.
    fn cell_corners(svg: &str) -> Vec<(f64, f64)> {
        let body = svg.split(r#"<g shape-rendering="crispEdges">"#).nth(1).unwrap();
        let body = body.split("</g>").next().unwrap();
        let mut out = Vec::new();
        for d in body.split(r#"d=""#).skip(1) {
            let d = d.split('"').next().unwrap();
            let nums: Vec<f64> = d
                .split(|c: char| c.is_ascii_alphabetic() || c == ' ')
                .filter(|t| !t.is_empty())
                .map(|t| t.parse().unwrap())
                .collect();
            // M x0 y0 H x1 V y1 H x0 z
            for q in nums.chunks(5) {
                out.push((q[0], q[1]));
                out.push((q[2], q[3]));
            }
        }
        out
    }

    #[test]
    fn a_panel_drawn_inside_its_plot_area_has_no_clip() {
        let panel = Panel::new("whole", grid())
            .with_endpoints(Point::new(2.5, 2.5), Point::new(7.5, 7.5))
            .with_path("plan", vec![Point::new(2.5, 2.5), Point::new(7.5, 7.5)], PathStyle::Planned);
        let svg = Figure::new("t", vec![panel]).to_svg();
        assert!(!svg.contains("clip-path"), "{svg}");
        assert_eq!(cell_corners(&svg).len(), 6, "three occupied cells, two corners each");
    }

    #[test]
    fn a_zoomed_view_draws_only_the_cells_in_view_and_clips_only_what_crosses_its_edge() {
        let mut panel =
            Panel::new("zoom", grid()).with_landmarks(vec![Point::new(0.5, 0.5), Point::new(5.5, 5.5)]);
        panel.view = Some(Bounds::new(4.0, 8.0, 4.0, 8.0).unwrap());
        let fig = Figure::new("t", vec![panel.clone()]);
        let svg = fig.to_svg();
        assert!(!svg.contains("clip-path"), "{svg}");
        let corners = cell_corners(&svg);
        assert_eq!(corners.len(), 2, "only the cell (5, 5) is in view: {corners:?}");
        // The landmark at (0.5, 0.5) lies outside the view and is left out; (5.5, 5.5) stays.
        assert_eq!(svg.matches(r##"fill="#d62728" stroke="#ffffff""##).count(), 1, "{svg}");
        // A plan that leaves the view is clipped to it.
        let panel =
            panel.with_path("plan", vec![Point::new(5.5, 5.5), Point::new(9.5, 5.5)], PathStyle::Planned);
        let svg = Figure::new("t", vec![panel]).to_svg();
        assert!(svg.contains(r#"clip-path="url(#plot0)""#), "{svg}");
    }

    /// The radii of a figure's red dots: its landmarks', and the legend's swatch (3.2).
    fn dot_radii(svg: &str) -> Vec<f64> {
        svg.split("<circle ")
            .skip(1)
            .filter(|c| c.contains(r##"fill="#d62728""##))
            .map(|c| c.split(r#"r=""#).nth(1).unwrap().split('"').next().unwrap().parse().unwrap())
            .collect()
    }

    #[test]
    fn a_landmark_dot_leaves_its_occupied_cell_visible_on_a_fine_grid() {
        let at = Point::new(5.05, 5.05);
        let figure = |cell_m: f64| {
            let spec = GridSpec::new(Bounds::new(0.0, 10.0, 0.0, 10.0).unwrap(), cell_m).unwrap();
            let mut g = OccupancyGrid::filled(spec, CellState::Free);
            g.set(spec.world_to_cell(at).unwrap(), CellState::Occupied);
            Figure::new("t", vec![Panel::new("p", g).with_landmarks(vec![at])]).to_svg()
        };
        // 0.1 m cells are a few pixels wide: the dot spans at most two thirds of its cell.
        let svg = figure(0.1);
        let corners = cell_corners(&svg);
        let cell_px = corners[1].0 - corners[0].0;
        let radii = dot_radii(&svg);
        assert_eq!(radii.len(), 2, "the landmark and the legend's swatch: {radii:?}");
        assert!(cell_px < 10.0 && 2.0 * radii[0] <= cell_px * 2.0 / 3.0 + 0.01, "{cell_px} px: {radii:?}");
        assert!(!svg.contains(r##"fill="#d62728" stroke="#ffffff""##), "no halo over the cell");
        // Cells wider than the dot keep it whole, with its halo.
        let svg = figure(1.0);
        assert_eq!(dot_radii(&svg), [3.2, 3.2]);
        assert!(svg.contains(r##"fill="#d62728" stroke="#ffffff""##));
    }

    #[test]
    fn grid_lines_are_one_png_pixel_on_pixel_centres_and_none_under_the_frame() {
        let scale = crate::figure::PNG_SCALE as f64;
        let mut panel = Panel::new("lines", grid());
        panel.grid_lines = Some(true);
        let svg = Figure::new("t", vec![panel]).to_svg();
        let d = svg.split(r##"stroke="#cacaca""##).next().unwrap().rsplit(r#"d=""#).next().unwrap();
        let d = d.split('"').next().unwrap();
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        for seg in d.split('M').skip(1) {
            let (at, rest) = seg.split_once(' ').unwrap();
            let vertical = rest.contains('V');
            let t: f64 =
                if vertical { at.parse().unwrap() } else { rest.split('H').next().unwrap().parse().unwrap() };
            // Within the 0.005 of the SVG's two decimals of a PNG pixel's centre.
            let png = t * scale;
            assert!((png - png.floor() - 0.5).abs() < 0.01, "{t} is {png} PNG px");
            if vertical { xs.push(t) } else { ys.push(t) }
        }
        // A 10 x 10 grid has 11 lines each way; the two on the frame are left out.
        assert_eq!((xs.len(), ys.len()), (9, 9), "{d}");
        assert!(svg.contains(r#"stroke-width="0.6667" fill="none" shape-rendering="crispEdges""#), "{svg}");
        // In the PNG each line is one pixel of its grey, between white ones.
        let png = image::load_from_memory(&crate::figure::render_png(&svg).unwrap()).unwrap().to_rgb8();
        let (x, y) = ((xs[3] * scale) as u32, ((ys[0] + ys[1]) / 2.0 * scale) as u32);
        let row = [png.get_pixel(x - 1, y).0, png.get_pixel(x, y).0, png.get_pixel(x + 1, y).0];
        assert_eq!(row, [[255; 3], [0xca; 3], [255; 3]]);
    }
}
