//! The UTIAS MRCLAM robot logs (Leung et al., IJRR 2011): odometry (`time v omega`), sightings
//! (`time barcode range bearing`) and the barcode each subject wears (`subject barcode`), each
//! after `#` comment lines, whitespace separated.
//!
//! Sightings name barcodes, not subjects: [`Log::new`] maps them through the barcodes to the
//! landmarks it is given, and counts, never uses, the sightings of other robots (subjects 1-5)
//! and of barcodes no subject wears.

use super::Landmark;
use crate::error::ParseError;
use crate::geometry::Point;
use std::path::Path;

/// One odometry row: the commanded speeds from `t` on, s, m/s, rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Odometry {
    pub t: f64,
    pub v: f64,
    pub omega: f64,
}

/// One camera sighting of a barcode: range (m) and bearing (rad, counter-clockwise from the
/// heading) at `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sighting {
    pub t: f64,
    pub barcode: u32,
    pub range: f64,
    pub bearing: f64,
}

/// The dataset's robots are subjects 1-5; landmarks are 6-20.
pub const ROBOT_SUBJECTS: std::ops::RangeInclusive<u32> = 1..=5;

/// The rows of a log, each of `N` numbers named by `fields`, in order of time where the first
/// field is a time (`timed`): a time before the one above it is an error.
fn rows<const N: usize>(
    text: &str,
    source_name: &str,
    fields: [&str; N],
    timed: bool,
) -> Result<Vec<(usize, [f64; N])>, ParseError> {
    let mut out: Vec<(usize, [f64; N])> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let body = line.trim();
        if body.is_empty() || body.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = body.split_whitespace().collect();
        if cols.len() != N {
            return Err(ParseError::new(
                source_name,
                format!("expected {N} columns ({}), found {}", fields.join(" "), cols.len()),
            )
            .at_line(line_no));
        }
        let mut v = [0.0; N];
        for (k, slot) in v.iter_mut().enumerate() {
            let x: f64 = cols[k].parse().map_err(|_| {
                ParseError::new(source_name, format!("expected a number, found `{}`", cols[k]))
                    .at_line(line_no)
                    .field(fields[k])
            })?;
            if !x.is_finite() {
                return Err(ParseError::new(
                    source_name,
                    format!("expected a finite number, found `{}`", cols[k]),
                )
                .at_line(line_no)
                .field(fields[k]));
            }
            *slot = x;
        }
        if timed
            && let Some((_, last)) = out.last()
            && v[0] < last[0]
        {
            return Err(ParseError::new(
                source_name,
                format!("time goes backwards: {} after {}", cols[0], last[0]),
            )
            .at_line(line_no)
            .field(fields[0]));
        }
        out.push((line_no, v));
    }
    if out.is_empty() {
        return Err(ParseError::new(source_name, "no data lines (only comments or blank lines)"));
    }
    Ok(out)
}

/// A whole number in a field, or an error naming it.
fn whole(x: f64, source_name: &str, line: usize, field: &str) -> Result<u32, ParseError> {
    if x >= 0.0 && x.fract() == 0.0 && x <= u32::MAX as f64 {
        Ok(x as u32)
    } else {
        Err(ParseError::new(source_name, format!("expected a whole number, found {x}"))
            .at_line(line)
            .field(field))
    }
}

pub fn parse_odometry(text: &str, source_name: &str) -> Result<Vec<Odometry>, ParseError> {
    Ok(rows(text, source_name, ["time", "v", "omega"], true)?
        .into_iter()
        .map(|(_, [t, v, omega])| Odometry { t, v, omega })
        .collect())
}

pub fn parse_sightings(text: &str, source_name: &str) -> Result<Vec<Sighting>, ParseError> {
    rows(text, source_name, ["time", "barcode", "range", "bearing"], true)?
        .into_iter()
        .map(|(line, [t, b, range, bearing])| {
            if range < 0.0 {
                return Err(ParseError::new(source_name, format!("a range cannot be negative: {range}"))
                    .at_line(line)
                    .field("range"));
            }
            Ok(Sighting { t, barcode: whole(b, source_name, line, "barcode")?, range, bearing })
        })
        .collect()
}

/// `(subject, barcode)` pairs.
pub fn parse_barcodes(text: &str, source_name: &str) -> Result<Vec<(u32, u32)>, ParseError> {
    let pairs = rows(text, source_name, ["subject", "barcode"], false)?;
    let mut out: Vec<(u32, u32)> = Vec::new();
    for (line, [s, b]) in pairs {
        let (subject, barcode) =
            (whole(s, source_name, line, "subject")?, whole(b, source_name, line, "barcode")?);
        if out.iter().any(|&(_, other)| other == barcode) {
            return Err(ParseError::new(source_name, format!("barcode {barcode} is worn twice"))
                .at_line(line)
                .field("barcode"));
        }
        out.push((subject, barcode));
    }
    Ok(out)
}

/// A sighting of a landmark: which one (its index in the landmarks given) and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkSighting {
    pub t: f64,
    pub landmark: usize,
    pub at: Point,
    pub range: f64,
    pub bearing: f64,
}

/// A robot's log, ready to filter: its odometry, and its sightings of known landmarks.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    pub odometry: Vec<Odometry>,
    pub sightings: Vec<LandmarkSighting>,
    /// Sightings of barcodes that other robots wear: counted, not used.
    pub robot_sightings: usize,
    /// Sightings of barcodes no subject wears, or of subjects with no landmark position.
    pub unknown_sightings: usize,
}

impl Log {
    pub fn new(
        odometry: Vec<Odometry>,
        sightings: &[Sighting],
        barcodes: &[(u32, u32)],
        landmarks: &[Landmark],
    ) -> Log {
        let (mut robot_sightings, mut unknown_sightings) = (0, 0);
        let mut known = Vec::new();
        for s in sightings {
            let subject = barcodes.iter().find(|&&(_, b)| b == s.barcode).map(|&(subject, _)| subject);
            match subject {
                Some(subject) if ROBOT_SUBJECTS.contains(&subject) => robot_sightings += 1,
                Some(subject) => match landmarks.iter().position(|l| l.id == subject) {
                    Some(k) => known.push(LandmarkSighting {
                        t: s.t,
                        landmark: k,
                        at: landmarks[k].position,
                        range: s.range,
                        bearing: s.bearing,
                    }),
                    None => unknown_sightings += 1,
                },
                None => unknown_sightings += 1,
            }
        }
        Log { odometry, sightings: known, robot_sightings, unknown_sightings }
    }

    /// Reads the three log files and pairs them with `landmarks`.
    pub fn load(
        odometry: &Path,
        sightings: &Path,
        barcodes: &Path,
        landmarks: &[Landmark],
    ) -> crate::error::Result<Log> {
        let read = |p: &Path| super::utias::read_text(p).map(|t| (t, p.display().to_string()));
        let (o, on) = read(odometry)?;
        let (s, sn) = read(sightings)?;
        let (b, bn) = read(barcodes)?;
        Ok(Log::new(
            parse_odometry(&o, &on)?,
            &parse_sightings(&s, &sn)?,
            &parse_barcodes(&b, &bn)?,
            landmarks,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_ds1_layouts() {
        let o = parse_odometry(
            "# Time v w\n1288971842.161    0.000\t\t 0.000  \n1288971842.281 0.1 -0.2\n",
            "c.dat",
        )
        .unwrap();
        assert_eq!(o[1], Odometry { t: 1288971842.281, v: 0.1, omega: -0.2 });
        let s = parse_sightings("# t s r b\n1288971842.218    9 \t 5.521\t\t -0.274  \n", "m.dat").unwrap();
        assert_eq!(s, [Sighting { t: 1288971842.218, barcode: 9, range: 5.521, bearing: -0.274 }]);
        let b = parse_barcodes("# s b\n  1 \t   5 \n  6 \t  63\n", "b.dat").unwrap();
        assert_eq!(b, [(1, 5), (6, 63)]);
    }

    #[test]
    fn errors_name_the_file_line_and_field() {
        let e = parse_odometry("# c\n1.0 0 0\n0.5 0 0\n", "c.dat").unwrap_err();
        assert_eq!(e.to_string(), "c.dat:3: field `time`: time goes backwards: 0.5 after 1");
        let e = parse_sightings("1.0 9 x 0.1\n", "m.dat").unwrap_err();
        assert_eq!(e.to_string(), "m.dat:1: field `range`: expected a number, found `x`");
        let e = parse_sightings("1.0 9.5 1 0.1\n", "m.dat").unwrap_err();
        assert_eq!(e.to_string(), "m.dat:1: field `barcode`: expected a whole number, found 9.5");
        let e = parse_sightings("1.0 9 -1 0.1\n", "m.dat").unwrap_err();
        assert!(e.to_string().starts_with("m.dat:1: field `range`: a range cannot be negative"), "{e}");
        let e = parse_barcodes("1 5\n2 5\n", "b.dat").unwrap_err();
        assert_eq!(e.to_string(), "b.dat:2: field `barcode`: barcode 5 is worn twice");
        assert!(
            parse_odometry("1.0 0\n", "c.dat")
                .unwrap_err()
                .to_string()
                .starts_with("c.dat:1: expected 3 columns")
        );
        assert!(parse_odometry("# only\n", "c.dat").is_err());
        assert!(parse_odometry("1.0 inf 0\n", "c.dat").is_err());
    }

    #[test]
    fn robots_and_unknown_barcodes_are_counted_not_used() {
        let landmarks = [Landmark { id: 6, position: Point::new(1.0, 2.0) }];
        let barcodes = [(1, 5), (6, 63), (7, 27)];
        let at = |barcode| Sighting { t: 0.0, barcode, range: 1.0, bearing: 0.0 };
        // A robot's barcode, a landmark's, a subject without a position, and no one's.
        let log = Log::new(Vec::new(), &[at(5), at(63), at(27), at(99)], &barcodes, &landmarks);
        assert_eq!((log.robot_sightings, log.unknown_sightings), (1, 2));
        assert_eq!(log.sightings.len(), 1);
        assert_eq!((log.sightings[0].landmark, log.sightings[0].at), (0, Point::new(1.0, 2.0)));
    }
}
