//! ROS map_server maps: a YAML file of metadata naming an image (PGM, PNG or BMP), read and
//! written with the semantics of Nav2's `nav2_map_server` (`map_io.cpp`), so that a map loads
//! here to the same `nav_msgs/OccupancyGrid` data it loads to in Nav2.
//!
//! **Reading.** Each pixel's grey value `v` (colour channels averaged; 16-bit samples scaled to
//! 8 bits) gives `p = (255 - v) / 255`, or `v / 255` with `negate`, computed in single
//! precision as Nav2 does. `trinary` (the default mode): `p >= occupied_thresh` is 100,
//! `p <= free_thresh` is 0, anything between is -1 (unknown). `scale`: the in-between values
//! become `round(100 (p - free) / (occupied - free))`. In both, a pixel with alpha below 255 is
//! unknown. `raw`: the grey value itself, and -1 outside 0..=100. The image's top row is the
//! map's highest row; cell (i, j) has its centre at `origin + ((i + 0.5) r, (j + 0.5) r)` in the
//! map's frame, turned by the origin's yaw into the world.
//!
//! **Writing** follows Nav2's map_saver: `trinary` writes 0 for occupied (values >= 65), 254 for
//! free (values <= 25) and 205 otherwise, with thresholds 0.65 and 0.196; `scale` writes grey
//! `(100 - value) / 100` and transparent pixels for unknown, as PNG; `raw` writes the value and
//! 255 for unknown. Numbers are written in full (map_saver rounds the resolution and origin to
//! three decimals), and `scale` maps get thresholds 0 and 1, so that every saved map reloads to
//! exactly the data it was saved from.
//!
//! **As a grid** (Nav2's static layer with its defaults): 100 is occupied, -1 unknown, and every
//! other value free, but in a `scale` map, whose values are graded costs `floor(value x 254 /
//! 100)`.

use super::utias::read_text;
use crate::error::{Error, ParseError, Result};
use crate::grid::{Bounds, CellState, GridSpec, MAX_CELLS, OccupancyGrid, SEARCH_BYTES_PER_CELL, cost};
use serde_norway::Value;
use std::path::{Path, PathBuf};

/// How image values become occupancy values (map_server's `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapMode {
    #[default]
    Trinary,
    Scale,
    Raw,
}

impl MapMode {
    pub fn name(self) -> &'static str {
        match self {
            MapMode::Trinary => "trinary",
            MapMode::Scale => "scale",
            MapMode::Raw => "raw",
        }
    }

    fn parse(s: &str) -> Option<MapMode> {
        match s {
            "trinary" => Some(MapMode::Trinary),
            "scale" => Some(MapMode::Scale),
            "raw" => Some(MapMode::Raw),
            _ => None,
        }
    }
}

/// What unknown cells (-1) mean to a planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnknownSpace {
    /// Nobody has seen them: do not plan through them (the default).
    #[default]
    Blocked,
    /// Plan through them as free (Nav2's `allow_unknown`).
    Free,
}

/// The YAML file's keys.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMetadata {
    /// The image, resolved against the YAML file's folder.
    pub image: PathBuf,
    /// Metres per cell.
    pub resolution: f64,
    /// The lower-left cell's corner in the world, and the map's yaw: `[x, y, yaw]`.
    pub origin: [f64; 3],
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    pub mode: MapMode,
    /// Keys gridnav does not know (real files carry e.g. `map_type`), with their lines.
    pub ignored_keys: Vec<(String, usize)>,
}

/// A loaded map: its metadata, its grid geometry and its `nav_msgs/OccupancyGrid` data.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMap {
    pub meta: MapMetadata,
    /// Cells of `resolution` from the origin, turned by the origin's yaw.
    pub spec: GridSpec,
    /// Row-major from the lower-left cell: -1 unknown, 0..=100 occupancy.
    pub data: Vec<i8>,
}

/// The 1-based line on which `key:` stands, for error messages (map files are flat mappings).
fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            let rest = l
                .strip_prefix(key)
                .or_else(|| l.strip_prefix(&format!("\"{key}\"")))
                .or_else(|| l.strip_prefix(&format!("'{key}'")));
            rest.is_some_and(|r| r.trim_start().starts_with(':'))
        })
        .map(|n| n + 1)
}

fn describe(v: &Value) -> String {
    match v {
        Value::Null => "nothing".into(),
        Value::Bool(b) => format!("`{b}`"),
        Value::Number(n) => format!("`{n}`"),
        Value::String(s) => format!("`{s}`"),
        Value::Sequence(s) => format!("a list of {}", s.len()),
        Value::Mapping(_) => "a mapping".into(),
        Value::Tagged(_) => "a tagged value".into(),
    }
}

/// A YAML scalar as a number, as yaml-cpp's `as<double>` reads it (quoted numbers too).
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// Parses map metadata; `dir` is the YAML file's folder, which a relative `image` is read from.
pub fn parse_yaml(text: &str, source_name: &str, dir: &Path) -> Result<MapMetadata, ParseError> {
    let doc: Value = serde_norway::from_str(text).map_err(|e| {
        let msg = format!("not valid YAML: {e}");
        match e.location() {
            Some(at) => ParseError::new(source_name, msg).at_line(at.line()),
            None => ParseError::new(source_name, msg),
        }
    })?;
    let Value::Mapping(map) = doc else {
        return Err(ParseError::new(
            source_name,
            format!("expected `key: value` lines (image, resolution, origin, ...), found {}", describe(&doc)),
        ));
    };
    const KEYS: [&str; 7] =
        ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"];
    let err = |key: &str, msg: String| {
        let e = ParseError::new(source_name, msg).field(key);
        match line_of(text, key) {
            Some(line) => e.at_line(line),
            None => e,
        }
    };
    let mut ignored_keys = Vec::new();
    for k in map.keys() {
        match k.as_str() {
            Some(name) if KEYS.contains(&name) => {}
            Some(name) => ignored_keys.push((name.to_string(), line_of(text, name).unwrap_or(0))),
            None => {
                return Err(ParseError::new(
                    source_name,
                    format!("a key must be text, found {}", describe(k)),
                ));
            }
        }
    }
    let get = |key: &str| -> Result<&Value, ParseError> {
        map.get(key)
            .ok_or_else(|| ParseError::new(source_name, format!("the `{key}` key is missing")).field(key))
    };
    let image = match get("image")? {
        Value::String(s) if !s.is_empty() => s.clone(),
        Value::String(_) => return Err(err("image", "the image name is empty".into())),
        other => {
            return Err(err("image", format!("expected the image file's name, found {}", describe(other))));
        }
    };
    let image = if Path::new(&image).is_absolute() { PathBuf::from(image) } else { dir.join(image) };
    let resolution = number(get("resolution")?).filter(|r| r.is_finite() && *r > 0.0).ok_or_else(|| {
        err("resolution", format!("expected metres per cell > 0, found {}", describe(&map["resolution"])))
    })?;
    let origin = match get("origin")? {
        Value::Sequence(items) if items.len() == 3 => {
            let mut o = [0.0; 3];
            for (slot, item) in o.iter_mut().zip(items) {
                *slot = number(item).filter(|v| v.is_finite()).ok_or_else(|| {
                    err(
                        "origin",
                        format!("expected three finite numbers [x, y, yaw], found {} in it", describe(item)),
                    )
                })?;
            }
            o
        }
        other => {
            return Err(err(
                "origin",
                format!("expected three numbers [x, y, yaw], found {}", describe(other)),
            ));
        }
    };
    let negate = match get("negate")? {
        Value::Bool(b) => *b,
        Value::Number(n) if n.as_i64() == Some(0) => false,
        Value::Number(n) if n.as_i64() == Some(1) => true,
        Value::String(s) if matches!(s.trim(), "0" | "1") => s.trim() == "1",
        other => {
            return Err(err("negate", format!("expected 0, 1, true or false, found {}", describe(other))));
        }
    };
    let thresh = |key: &str| -> Result<f64, ParseError> {
        number(get(key)?)
            .filter(|t| (0.0..=1.0).contains(t))
            .ok_or_else(|| err(key, format!("expected a number from 0 to 1, found {}", describe(&map[key]))))
    };
    let occupied_thresh = thresh("occupied_thresh")?;
    let free_thresh = thresh("free_thresh")?;
    if free_thresh > occupied_thresh {
        return Err(err(
            "free_thresh",
            format!("free_thresh {free_thresh} is above occupied_thresh {occupied_thresh}"),
        ));
    }
    let mode = match map.get("mode") {
        None => MapMode::Trinary,
        Some(Value::String(s)) => MapMode::parse(s)
            .ok_or_else(|| err("mode", format!("unknown mode `{s}`; expected trinary, scale or raw")))?,
        Some(other) => {
            return Err(err("mode", format!("expected trinary, scale or raw, found {}", describe(other))));
        }
    };
    Ok(MapMetadata { image, resolution, origin, negate, occupied_thresh, free_thresh, mode, ignored_keys })
}

/// A decoded image: grey values row by row from the top, and alpha where the image has it.
struct Pixels {
    width: u32,
    height: u32,
    grey: Vec<u8>,
    alpha: Option<Vec<u8>>,
}

fn decode_image(bytes: &[u8], path: &Path) -> Result<Pixels> {
    let name = path.display().to_string();
    let bad = |msg: String| Error::Parse(ParseError::new(name.clone(), msg));
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(format!("cannot read the image: {e}")))
    };
    let first = reader()?;
    if first.format().is_none() {
        return Err(bad("not a PGM, PNG or BMP image".into()));
    }
    let (width, height) =
        first.into_dimensions().map_err(|e| bad(format!("cannot read the image's header: {e}")))?;
    if width == 0 || height == 0 {
        return Err(bad(format!("the image is {width} x {height} pixels: it has no cells")));
    }
    let cells = width as u64 * height as u64;
    if cells > MAX_CELLS {
        return Err(bad(format!(
            "the image is {width} x {height} pixels; its grid would need about {} bytes, refusing above {} bytes",
            cells.saturating_mul(SEARCH_BYTES_PER_CELL),
            MAX_CELLS * SEARCH_BYTES_PER_CELL
        )));
    }
    let mut decoder = reader()?;
    decoder.no_limits();
    let img = decoder.decode().map_err(|e| bad(format!("cannot decode the image: {e}")))?;
    use image::DynamicImage as D;
    let to8 = |v: u16| ((v as u32 * 255 + 32767) / 65535) as u8;
    let avg = |r: u32, g: u32, b: u32| ((r + g + b + 1) / 3) as u8;
    let with_alpha = |(grey, alpha): (Vec<u8>, Vec<u8>)| (grey, Some(alpha));
    let (grey, alpha): (Vec<u8>, Option<Vec<u8>>) = match img {
        D::ImageLuma8(b) => (b.into_raw(), None),
        D::ImageLumaA8(b) => with_alpha(b.pixels().map(|p| (p[0], p[1])).unzip()),
        D::ImageRgb8(b) => (b.pixels().map(|p| avg(p[0] as u32, p[1] as u32, p[2] as u32)).collect(), None),
        D::ImageRgba8(b) => {
            with_alpha(b.pixels().map(|p| (avg(p[0] as u32, p[1] as u32, p[2] as u32), p[3])).unzip())
        }
        D::ImageLuma16(b) => (b.pixels().map(|p| to8(p[0])).collect(), None),
        D::ImageLumaA16(b) => with_alpha(b.pixels().map(|p| (to8(p[0]), to8(p[1]))).unzip()),
        D::ImageRgb16(b) => {
            (b.pixels().map(|p| avg(to8(p[0]) as u32, to8(p[1]) as u32, to8(p[2]) as u32)).collect(), None)
        }
        D::ImageRgba16(b) => with_alpha(
            b.pixels()
                .map(|p| (avg(to8(p[0]) as u32, to8(p[1]) as u32, to8(p[2]) as u32), to8(p[3])))
                .unzip(),
        ),
        other => {
            return Err(bad(format!(
                "pixels of type {:?} are not supported (8 or 16 bits per channel)",
                other.color()
            )));
        }
    };
    Ok(Pixels { width, height, grey, alpha })
}

/// Occupancy values from pixels, as Nav2's `loadMapFromFile`: single-precision arithmetic, the
/// thresholds rounded to single precision, the image flipped so that its top row comes last.
fn occupancy(meta: &MapMetadata, px: &Pixels) -> Vec<i8> {
    let (w, h) = (px.width as usize, px.height as usize);
    let (occ, free) = (meta.occupied_thresh as f32, meta.free_thresh as f32);
    let value = |k: usize| -> i8 {
        let v = px.grey[k];
        if meta.mode == MapMode::Raw {
            return if v <= 100 { v as i8 } else { -1 };
        }
        if px.alpha.as_ref().is_some_and(|a| a[k] < 255) {
            return -1;
        }
        let n = v as f32 / 255.0;
        let p = if meta.negate { n } else { 1.0 - n };
        if p >= occ {
            100
        } else if p <= free {
            0
        } else if meta.mode == MapMode::Scale {
            (((p - free) / (occ - free)) * 100.0).round() as i8
        } else {
            -1
        }
    };
    let mut data = Vec::with_capacity(w * h);
    for row in (0..h).rev() {
        data.extend((0..w).map(|col| value(row * w + col)));
    }
    data
}

impl RosMap {
    /// Reads a map's YAML file and its image.
    pub fn load(yaml: &Path) -> Result<RosMap> {
        let text = read_text(yaml)?;
        let dir = yaml.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let meta = parse_yaml(&text, &yaml.display().to_string(), dir)?;
        let bytes = std::fs::read(&meta.image)
            .map_err(|source| Error::Read { path: meta.image.clone(), error: source })?;
        Self::from_image_bytes(meta, &bytes)
    }

    /// A map from its metadata and the image file's bytes (the fuzz target's way in).
    pub fn from_image_bytes(meta: MapMetadata, bytes: &[u8]) -> Result<RosMap> {
        let px = decode_image(bytes, &meta.image)?;
        let [x, y, yaw] = meta.origin;
        let r = meta.resolution;
        let spec = GridSpec::new(Bounds::new(x, x + px.width as f64 * r, y, y + px.height as f64 * r)?, r)
            .and_then(|s| {
                // Extents of whole cells by construction; only rounding at huge offsets disagrees.
                if (s.cols(), s.rows()) == (px.width, px.height) {
                    Ok(s)
                } else {
                    Err(crate::error::GridError::BadCellSize(r))
                }
            })
            .map_err(|e| {
                ParseError::new(meta.image.display().to_string(), format!("{e}")).field("resolution")
            })?
            .with_yaw(yaw);
        let data = occupancy(&meta, &px);
        Ok(RosMap { meta, spec, data })
    }

    /// The map as a grid, as Nav2's static layer reads it: 100 occupied (254), -1 unknown (255,
    /// or free as asked); a `scale` map's other values graded as `floor(value x 254 / 100)`, and
    /// a trinary or raw map's free (the layer's `trinary_costmap` default).
    pub fn grid(&self, unknown: UnknownSpace) -> OccupancyGrid {
        let unmapped = match unknown {
            UnknownSpace::Blocked => cost::NO_INFORMATION,
            UnknownSpace::Free => cost::FREE,
        };
        let graded = self.meta.mode == MapMode::Scale;
        let costs = self
            .data
            .iter()
            .map(|&v| match v {
                100.. => cost::LETHAL,
                ..0 => unmapped,
                v if graded => (v as u32 * cost::LETHAL as u32 / 100) as u8,
                _ => cost::FREE,
            })
            .collect();
        OccupancyGrid::from_costs(self.spec, costs).expect("one value per cell")
    }

    /// The image file's name, without its folder (for captions and legends).
    pub fn file_name(&self) -> String {
        self.meta
            .image
            .file_name()
            .map_or_else(|| self.meta.image.display().to_string(), |n| n.to_string_lossy().into())
    }
}

/// `nav_msgs/OccupancyGrid` values of any grid, by Nav2's costmap-to-occupancy translation:
/// free 0, graded costs 1..=252 to `1 + 97 (cost - 1) / 251`, inscribed (or inflated) 99,
/// occupied 100, unknown and unsensed -1.
pub fn occupancy_values(grid: &OccupancyGrid) -> Vec<i8> {
    (0..grid.spec().len())
        .map(|i| match (grid.at(i), grid.cost_at(i)) {
            (CellState::Unknown, _) => -1,
            (_, cost::FREE) => 0,
            (_, c @ 1..=cost::MAX_GRADED) => (1 + 97 * (c as i32 - 1) / 251) as i8,
            (_, cost::INSCRIBED) => 99,
            (_, cost::LETHAL) => 100,
            (_, cost::NO_INFORMATION) => -1,
        })
        .collect()
}

/// A map as map_saver writes it: the YAML text and the image bytes, for `spec` and `data`.
/// `image_name` is the image's file name as the YAML names it (beside the YAML file).
///
/// # Panics
/// When `data` does not hold one value per cell of `spec`.
pub fn encode(spec: &GridSpec, data: &[i8], mode: MapMode, image_name: &str) -> Result<(String, Vec<u8>)> {
    let (w, h) = (spec.cols() as usize, spec.rows() as usize);
    assert_eq!(data.len(), w * h, "one value per cell");
    // Image rows from the top: data row h - 1 first.
    let rows = || (0..h).rev().flat_map(move |r| (0..w).map(move |c| data[r * w + c]));
    let mut bytes = Vec::new();
    let fail = |e: image::ImageError| Error::Figure(format!("cannot encode the map image: {e}"));
    let (occupied_thresh, free_thresh) = match mode {
        MapMode::Trinary => {
            let grey: Vec<u8> = rows()
                .map(|v| match v {
                    ..0 | 101.. => 205,
                    0..=25 => 254,
                    65..=100 => 0,
                    _ => 205,
                })
                .collect();
            write_pgm(&mut bytes, spec, &grey).map_err(fail)?;
            (0.65, 0.196)
        }
        MapMode::Raw => {
            let grey: Vec<u8> = rows().map(|v| if (0..=100).contains(&v) { v as u8 } else { 255 }).collect();
            write_pgm(&mut bytes, spec, &grey).map_err(fail)?;
            (0.65, 0.25)
        }
        MapMode::Scale => {
            let rgba: Vec<u8> = rows()
                .flat_map(|v| {
                    if (0..=100).contains(&v) {
                        let g = (255.0 * (100 - v) as f64 / 100.0).round() as u8;
                        [g, g, g, 255]
                    } else {
                        [128, 128, 128, 0]
                    }
                })
                .collect();
            use image::ImageEncoder;
            image::codecs::png::PngEncoder::new(&mut bytes)
                .write_image(&rgba, spec.cols(), spec.rows(), image::ExtendedColorType::Rgba8)
                .map_err(fail)?;
            (1.0, 0.0)
        }
    };
    let o = spec.origin();
    let yaml = format!(
        "image: {image_name}\nmode: {}\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\noccupied_thresh: {occupied_thresh}\nfree_thresh: {free_thresh}\n",
        mode.name(),
        spec.cell_m(),
        o.x,
        o.y,
        spec.yaw()
    );
    Ok((yaml, bytes))
}

fn write_pgm(out: &mut Vec<u8>, spec: &GridSpec, grey: &[u8]) -> image::ImageResult<()> {
    use image::ImageEncoder;
    use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
    PnmEncoder::new(out).with_subtype(PnmSubtype::Graymap(SampleEncoding::Binary)).write_image(
        grey,
        spec.cols(),
        spec.rows(),
        image::ExtendedColorType::L8,
    )
}

/// Writes `OUT.yaml` and its image (`OUT.pgm`, or `OUT.png` in scale mode, which needs alpha)
/// as one set: both land or neither. Returns the two paths.
pub fn save(out: &Path, spec: &GridSpec, data: &[i8], mode: MapMode) -> Result<(PathBuf, PathBuf)> {
    let ext = if mode == MapMode::Scale { "png" } else { "pgm" };
    let base = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let base = base.strip_suffix(".yaml").unwrap_or(&base).to_string();
    if base.is_empty() {
        return Err(Error::Write {
            path: out.to_path_buf(),
            error: std::io::Error::other("not a file name"),
        });
    }
    let dir = out.parent().unwrap_or(Path::new(""));
    let image_name = format!("{base}.{ext}");
    let (yaml, image) = encode(spec, data, mode, &image_name)?;
    let (yaml_path, image_path) = (dir.join(format!("{base}.yaml")), dir.join(&image_name));
    crate::output::write_all_atomic(&[(&yaml_path, yaml.as_bytes()), (&image_path, &image)])?;
    Ok((yaml_path, image_path))
}

#[cfg(test)]
mod tests {
    use super::*;

    const YAML: &str = "image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    fn meta(text: &str) -> Result<MapMetadata, ParseError> {
        parse_yaml(text, "m.yaml", Path::new("maps"))
    }

    fn pgm(w: u32, h: u32, px: &[u8]) -> Vec<u8> {
        let mut b = format!("P5\n{w} {h}\n255\n").into_bytes();
        b.extend_from_slice(px);
        b
    }

    #[test]
    fn trinary_thresholds_and_the_flip() {
        let m = meta(YAML).unwrap();
        assert_eq!(m.image, Path::new("maps/m.pgm"));
        assert_eq!(m.mode, MapMode::Trinary);
        // Top row: black (occupied), white (free); bottom row: 205 (unknown), 254 (free).
        let map = RosMap::from_image_bytes(m, &pgm(2, 2, &[0, 255, 205, 254])).unwrap();
        assert_eq!(map.data, [-1, 0, 100, 0]);
        assert_eq!((map.spec.cols(), map.spec.rows()), (2, 2));
        let c = map.spec.cell_to_world(crate::grid::Cell::new(1, 1));
        assert_eq!((c.x, c.y), (1.75, 2.75));
    }

    #[test]
    fn scale_and_raw_and_negate() {
        let scale = YAML.replace("free_thresh: 0.196", "free_thresh: 0.2\nmode: scale");
        let map = RosMap::from_image_bytes(meta(&scale).unwrap(), &pgm(3, 1, &[128, 250, 10])).unwrap();
        // p = 127/255 = 0.498: 100 (0.498 - 0.2) / 0.45 = 66.2 -> 66.
        assert_eq!(map.data, [66, 0, 100]);
        let raw = YAML.replace("negate: 0", "negate: 0\nmode: raw");
        let map = RosMap::from_image_bytes(meta(&raw).unwrap(), &pgm(3, 1, &[0, 100, 101])).unwrap();
        assert_eq!(map.data, [0, 100, -1]);
        let neg = YAML.replace("negate: 0", "negate: true");
        let map = RosMap::from_image_bytes(meta(&neg).unwrap(), &pgm(2, 1, &[0, 255])).unwrap();
        assert_eq!(map.data, [0, 100]);
    }

    #[test]
    fn unknown_keys_are_listed_and_errors_name_line_and_key() {
        let m = meta(&format!("{YAML}map_type: occupancy\n")).unwrap();
        assert_eq!(m.ignored_keys, [("map_type".to_string(), 7)]);
        let e = meta(&YAML.replace("0.5", "-1")).unwrap_err();
        assert_eq!((e.line, e.field.as_deref()), (Some(2), Some("resolution")), "{e}");
        let e = meta(&YAML.replace("[1.0, 2.0, 0.0]", "[1.0, 2.0]")).unwrap_err();
        assert_eq!((e.line, e.field.as_deref()), (Some(3), Some("origin")), "{e}");
        let e = meta(&YAML.replace("free_thresh: 0.196", "free_thresh: 0.7")).unwrap_err();
        assert!(e.to_string().contains("above occupied_thresh"), "{e}");
        let e = meta(&YAML.replace("negate: 0", "negate: 2")).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("negate"));
        let e = meta(&YAML.replace("image: m.pgm\n", "")).unwrap_err();
        assert!(e.to_string().contains("`image` key is missing"), "{e}");
        let e = meta("image: [unclosed\n").unwrap_err();
        assert!(e.line.is_some(), "{e}");
    }

    #[test]
    fn every_mode_reloads_what_it_saved() {
        let spec = GridSpec::with_size(3, 2, 0.05).unwrap().with_yaw(0.25);
        let data: Vec<i8> = vec![-1, 0, 100, 37, 99, 1];
        for mode in [MapMode::Scale, MapMode::Raw] {
            let (yaml, image) = encode(&spec, &data, mode, "x").unwrap();
            let m = parse_yaml(&yaml, "x.yaml", Path::new("")).unwrap();
            let back = RosMap::from_image_bytes(m, &image).unwrap();
            assert_eq!(back.data, data, "{mode:?}");
            assert_eq!(back.spec, spec);
        }
        let trinary: Vec<i8> = vec![-1, 0, 100, 0, 100, -1];
        let (yaml, image) = encode(&spec, &trinary, MapMode::Trinary, "x").unwrap();
        let back =
            RosMap::from_image_bytes(parse_yaml(&yaml, "x.yaml", Path::new("")).unwrap(), &image).unwrap();
        assert_eq!(back.data, trinary);
    }

    #[test]
    fn truncated_and_empty_images_are_errors() {
        let m = meta(YAML).unwrap();
        let e = RosMap::from_image_bytes(m.clone(), &pgm(4, 4, &[0; 7])).unwrap_err();
        assert!(e.to_string().contains("maps/m.pgm"), "{e}");
        assert!(RosMap::from_image_bytes(m.clone(), b"P5\n0 3\n255\n").is_err());
        assert!(RosMap::from_image_bytes(m.clone(), b"P5\n3 3\n0\n").is_err());
        assert!(RosMap::from_image_bytes(m, b"hello").is_err());
    }
}
