//! UTIAS MRCLAM landmark ground truth: `# comment` lines, then one landmark per line as
//! `subject x y x_std y_std` (whitespace separated, metres).

use super::Landmark;
use crate::error::{Error, ParseError};
use crate::geometry::Point;
use std::path::Path;

/// Parses a landmark file; `source_name` is quoted in errors.
pub fn parse(text: &str, source_name: &str) -> Result<Vec<Landmark>, ParseError> {
    const FIELDS: [&str; 5] = ["subject", "x", "y", "x_std", "y_std"];
    let mut landmarks = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let body = line.trim();
        if body.is_empty() || body.starts_with('#') {
            continue;
        }
        let err = |field: &str, message: String| {
            ParseError::new(source_name, message).at_line(line_no).field(field)
        };
        let cols: Vec<&str> = body.split_whitespace().collect();
        if cols.len() != FIELDS.len() {
            return Err(ParseError::new(
                source_name,
                format!("expected 5 columns (subject x y x_std y_std), found {}", cols.len()),
            )
            .at_line(line_no));
        }
        let id: u32 = cols[0]
            .parse()
            .map_err(|_| err("subject", format!("expected a whole number, found `{}`", cols[0])))?;
        let mut v = [0.0; 4];
        for (k, slot) in v.iter_mut().enumerate() {
            let field = FIELDS[k + 1];
            let x: f64 = cols[k + 1]
                .parse()
                .map_err(|_| err(field, format!("expected a number, found `{}`", cols[k + 1])))?;
            if !x.is_finite() {
                return Err(err(field, format!("expected a finite number, found `{}`", cols[k + 1])));
            }
            if k >= 2 && x < 0.0 {
                return Err(err(field, format!("a standard deviation cannot be negative: {x}")));
            }
            *slot = x;
        }
        if landmarks.iter().any(|l: &Landmark| l.id == id) {
            return Err(err("subject", format!("landmark {id} appears twice")));
        }
        landmarks.push(Landmark { id, position: Point::new(v[0], v[1]) });
    }
    if landmarks.is_empty() {
        return Err(ParseError::new(source_name, "no landmark lines (only comments or blank lines)"));
    }
    Ok(landmarks)
}

/// Reads a landmark file from disk.
pub fn load(path: &Path) -> crate::error::Result<Vec<Landmark>> {
    let text = read_text(path)?;
    Ok(parse(&text, &path.display().to_string())?)
}

/// Reads a text file, with an error naming it when it is missing or not UTF-8.
pub(crate) fn read_text(path: &Path) -> crate::error::Result<String> {
    let bytes =
        std::fs::read(path).map_err(|source| Error::Read { path: path.to_path_buf(), error: source })?;
    String::from_utf8(bytes).map_err(|e| {
        let line = e.as_bytes()[..e.utf8_error().valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        ParseError::new(path.display().to_string(), "not a text file (invalid UTF-8)").at_line(line).into()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_ds1_layout() {
        let text = "# header\n# Subject x y\n  6 \t 1.88032539 \t -5.57229508 \t 0.00001974 \t 0.00004067 \n";
        let l = parse(text, "lm.dat").unwrap();
        assert_eq!(l, vec![Landmark { id: 6, position: Point::new(1.88032539, -5.57229508) }]);
    }

    #[test]
    fn errors_name_line_and_field() {
        let e = parse("# c\n6 1.0 abc 0 0\n", "lm.dat").unwrap_err();
        assert_eq!(e.to_string(), "lm.dat:2: field `y`: expected a number, found `abc`");
        let e = parse("6 1.0 2.0\n", "lm.dat").unwrap_err();
        assert!(e.to_string().starts_with("lm.dat:1: expected 5 columns"), "{e}");
        assert!(parse("6 NaN 2.0 0 0\n", "lm.dat").is_err());
        assert!(parse("# only\n\n", "lm.dat").is_err());
    }
}
