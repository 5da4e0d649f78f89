//! gridnav's scenario format: one TOML file with bounds, landmarks and named cases.
//!
//! `scenarios/ds1.toml` in the repository is the built-in world and documents every key.
//! Unknown keys, duplicate case names, non-finite numbers and cases whose start or goal lies
//! outside the bounds are errors that name the file, line and field.

use super::{Case, Landmark, World};
use crate::error::ParseError;
use crate::geometry::Point;
use crate::grid::{Bounds, InflationShape};
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    #[serde(default)]
    source: String,
    bounds: Spanned<RawBounds>,
    #[serde(default)]
    landmark: Vec<Spanned<RawLandmark>>,
    #[serde(default)]
    terrain: Vec<Spanned<RawTerrain>>,
    #[serde(default)]
    case: Vec<Spanned<RawCase>>,
    #[serde(default)]
    sensor: Option<Spanned<RawSensor>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSensor {
    min_range: Option<f64>,
    max_range: Option<f64>,
    field_of_view: Option<f64>,
    sd_range: Option<f64>,
    sd_bearing: Option<f64>,
    rate: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTerrain {
    class: Option<String>,
    cost: Option<i64>,
    rect: Option<[f64; 4]>,
    polygon: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBounds {
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLandmark {
    id: u32,
    x: f64,
    y: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    name: String,
    start: [f64; 2],
    goal: [f64; 2],
    cell: f64,
    #[serde(default)]
    inflation: f64,
    #[serde(default)]
    shape: InflationShape,
}

/// Parses a scenario; `source_name` (usually the file name) is quoted in errors.
pub fn parse(text: &str, source_name: &str) -> Result<World, ParseError> {
    let line_of = |span: Range<usize>| text[..span.start.min(text.len())].matches('\n').count() + 1;
    let err = |span: Range<usize>, field: &str, message: String| {
        ParseError::new(source_name, message).at_line(line_of(span)).field(field)
    };
    let file: File = toml::from_str(text).map_err(|e| {
        let pe = ParseError::new(source_name, e.message().to_string());
        match e.span() {
            Some(span) => pe.at_line(line_of(span)),
            None => pe,
        }
    })?;

    let span = file.bounds.span();
    let b = file.bounds.into_inner();
    let bounds =
        Bounds::new(b.xmin, b.xmax, b.ymin, b.ymax).map_err(|e| err(span, "bounds", e.to_string()))?;

    let mut landmarks = Vec::with_capacity(file.landmark.len());
    for raw in file.landmark {
        let span = raw.span();
        let l = raw.into_inner();
        for (field, v) in [("x", l.x), ("y", l.y)] {
            if !v.is_finite() {
                return Err(err(span, field, format!("landmark {} has a non-finite {field}: {v}", l.id)));
            }
        }
        landmarks.push(Landmark { id: l.id, position: Point::new(l.x, l.y) });
    }

    let mut terrain = Vec::with_capacity(file.terrain.len());
    for raw in file.terrain {
        let span = raw.span();
        let t = raw.into_inner();
        let (class, cost) = match (t.class, t.cost) {
            (Some(_), Some(_)) => {
                return Err(err(span, "cost", "give a terrain `class` or a `cost`, not both".into()));
            }
            (None, None) => {
                return Err(err(span, "cost", "a terrain needs a `class` or a `cost` (1 to 252)".into()));
            }
            (None, Some(c)) => match u8::try_from(c) {
                Ok(c @ 1..=252) => ("terrain".to_string(), c),
                _ => {
                    return Err(err(
                        span,
                        "cost",
                        format!("a terrain cost must be 1 to 252 (253 and above are obstacles), got {c}"),
                    ));
                }
            },
            (Some(name), None) => match super::TERRAIN_CLASSES.iter().find(|(n, _)| *n == name) {
                Some(&(n, c)) => (n.to_string(), c),
                None => {
                    let names: Vec<_> =
                        super::TERRAIN_CLASSES.iter().map(|(n, c)| format!("{n} ({c})")).collect();
                    return Err(err(
                        span,
                        "class",
                        format!("unknown terrain class `{name}`; the classes: {}", names.join(", ")),
                    ));
                }
            },
        };
        let region = match (t.rect, t.polygon) {
            (Some([xmin, xmax, ymin, ymax]), None) => super::Region::Rect(
                Bounds::new(xmin, xmax, ymin, ymax).map_err(|e| err(span.clone(), "rect", e.to_string()))?,
            ),
            (None, Some(v)) => {
                if v.len() < 3 || v.iter().flatten().any(|c| !c.is_finite()) {
                    return Err(err(
                        span,
                        "polygon",
                        "a polygon needs at least 3 finite vertices [x, y]".into(),
                    ));
                }
                super::Region::Polygon(v.into_iter().map(|[x, y]| Point::new(x, y)).collect())
            }
            _ => {
                return Err(err(
                    span,
                    "rect",
                    "a terrain needs a `rect` [xmin, xmax, ymin, ymax] or a `polygon`, not both".into(),
                ));
            }
        };
        terrain.push(super::Terrain { class, cost, region });
    }

    let mut cases: Vec<Case> = Vec::with_capacity(file.case.len());
    for raw in file.case {
        let span = raw.span();
        let c = raw.into_inner();
        if cases.iter().any(|o| o.name.eq_ignore_ascii_case(&c.name)) {
            return Err(err(span, "name", format!("duplicate case name `{}`", c.name)));
        }
        let numbers =
            [("start", c.start[0]), ("start", c.start[1]), ("goal", c.goal[0]), ("goal", c.goal[1])];
        for (field, v) in numbers.into_iter().chain([("cell", c.cell), ("inflation", c.inflation)]) {
            if !v.is_finite() {
                return Err(err(
                    span.clone(),
                    field,
                    format!("case `{}`: {field} must be finite, got {v}", c.name),
                ));
            }
        }
        if c.cell <= 0.0 {
            return Err(err(span, "cell", format!("case `{}`: cell must be > 0 m, got {}", c.name, c.cell)));
        }
        if c.inflation < 0.0 {
            return Err(err(span, "inflation", format!("case `{}`: inflation must be >= 0 m", c.name)));
        }
        let start = Point::new(c.start[0], c.start[1]);
        let goal = Point::new(c.goal[0], c.goal[1]);
        for (field, p) in [("start", start), ("goal", goal)] {
            if !bounds.contains(p) {
                return Err(err(
                    span.clone(),
                    field,
                    format!("case `{}`: {field} ({}, {}) is outside the bounds", c.name, p.x, p.y),
                ));
            }
        }
        cases.push(Case {
            name: c.name,
            start,
            goal,
            cell_m: c.cell,
            inflation_m: c.inflation,
            shape: c.shape,
        });
    }

    let sensor = match file.sensor {
        None => None,
        Some(raw) => {
            let span = raw.span();
            let r = raw.into_inner();
            let d = crate::control::SensorModel::default();
            let model = crate::control::SensorModel {
                range: (r.min_range.unwrap_or(d.range.0), r.max_range.unwrap_or(d.range.1)),
                field_of_view: r.field_of_view.unwrap_or(d.field_of_view),
                sd_range: r.sd_range.unwrap_or(d.sd_range),
                sd_bearing: r.sd_bearing.unwrap_or(d.sd_bearing),
                rate: r.rate.unwrap_or(d.rate),
            };
            model.check().map_err(|(field, message)| err(span, field, message))?;
            Some(model)
        }
    };
    Ok(World { name: file.name, source: file.source, bounds, landmarks, terrain, cases, sensor })
}

/// Reads and parses a scenario file.
pub fn load(path: &std::path::Path) -> crate::error::Result<World> {
    let text = super::utias::read_text(path)?;
    Ok(parse(&text, &path.display().to_string())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = "name = \"mini\"\n[bounds]\nxmin = 0.0\nxmax = 4.0\nymin = 0.0\nymax = 4.0\n";

    #[test]
    fn unknown_keys_are_named_with_their_line() {
        let text = format!("{MINI}colour = 3\n");
        let e = parse(&text, "s.toml").unwrap_err();
        assert_eq!(e.line, Some(7), "{e}");
        assert!(e.to_string().contains("colour"), "{e}");
    }

    #[test]
    fn duplicate_case_names_are_an_error() {
        let case = "[[case]]\nname = \"A\"\nstart = [0.5, 0.5]\ngoal = [1.5, 1.5]\ncell = 1.0\n";
        let e = parse(&format!("{MINI}{case}{case}"), "s.toml").unwrap_err();
        assert!(e.message.contains("duplicate"), "{e}");
        assert_eq!(e.line, Some(12), "the second [[case]] header");
    }

    #[test]
    fn a_start_outside_the_bounds_is_an_error() {
        let case = "[[case]]\nname = \"A\"\nstart = [9.5, 0.5]\ngoal = [1.5, 1.5]\ncell = 1.0\n";
        let e = parse(&format!("{MINI}{case}"), "s.toml").unwrap_err();
        assert_eq!(e.field.as_deref(), Some("start"), "{e}");
    }

    #[test]
    fn a_sensor_section_sets_the_camera_and_is_checked() {
        let w = parse(&format!("{MINI}[sensor]\nmax_range = 3.0\nrate = 1.0\n"), "s.toml").unwrap();
        let m = w.sensor.unwrap();
        assert_eq!((m.range, m.rate, m.sd_range), ((0.5, 3.0), 1.0, 0.05));
        for (section, field) in [
            ("max_range = 0.2", "max_range"),
            ("rate = 1.5", "rate"),
            ("sd_bearing = 0.0", "sd_bearing"),
            ("field_of_view = -1.0", "field_of_view"),
        ] {
            let e = parse(&format!("{MINI}[sensor]\n{section}\n"), "s.toml").unwrap_err().to_string();
            assert!(e.contains(field) && e.contains("s.toml"), "{e}");
        }
        let e = parse(&format!("{MINI}[sensor]\nrange = 3.0\n"), "s.toml").unwrap_err().to_string();
        assert!(e.contains("unknown field `range`"), "{e}");
    }

    #[test]
    fn terrain_by_class_or_cost_in_rectangles_and_polygons() {
        let text = format!(
            "{MINI}[[terrain]]\nclass = \"sand\"\nrect = [0.0, 2.0, 0.0, 4.0]\n[[terrain]]\ncost = 200\npolygon = [[2.0, 0.0], [4.0, 0.0], [4.0, 2.0]]\n"
        );
        let w = parse(&text, "s.toml").unwrap();
        assert_eq!(w.terrain.len(), 2);
        let g = w.grid(1.0, crate::grid::Inflation::NONE).unwrap();
        use crate::grid::Cell;
        assert_eq!(g.cost(Cell::new(0, 3)), 120);
        assert_eq!(g.cost(Cell::new(3, 0)), 200, "(3.5, 0.5) is inside the triangle");
        assert_eq!(g.cost(Cell::new(2, 1)), 0, "(2.5, 1.5) is outside it");
        let e =
            parse(&format!("{MINI}[[terrain]]\nclass = \"lava\"\nrect = [0.0, 1.0, 0.0, 1.0]\n"), "s.toml")
                .unwrap_err();
        assert!(e.to_string().contains("unknown terrain class `lava`"), "{e}");
        let e = parse(&format!("{MINI}[[terrain]]\ncost = 253\nrect = [0.0, 1.0, 0.0, 1.0]\n"), "s.toml")
            .unwrap_err();
        assert_eq!(e.field.as_deref(), Some("cost"), "{e}");
    }

    #[test]
    fn inverted_bounds_are_an_error() {
        let e = parse("name = \"x\"\n[bounds]\nxmin = 1.0\nxmax = 0.0\nymin = 0.0\nymax = 1.0\n", "s.toml")
            .unwrap_err();
        assert_eq!(e.field.as_deref(), Some("bounds"), "{e}");
    }
}
