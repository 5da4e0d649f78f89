//! docs/formats.md names every field the commands write: the keys of `plan --json` (offline and
//! online), `drive --json` (one run and `--runs`), and `gridnav eval`'s `runs.csv`,
//! `summary.csv`, `summary.json` and `experiment.json`, each of which must appear in backticks.

use std::collections::BTreeSet;

mod common;

fn gridnav(args: &[&str], dir: &std::path::Path) -> String {
    common::gridnav_in(dir, args)
}

/// Every object key in a JSON value, at any depth (arrays of objects through their first).
fn keys(v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                out.insert(k.clone());
                keys(x, out);
            }
        }
        serde_json::Value::Array(a) => {
            if let Some(x) = a.first() {
                keys(x, out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_field_the_commands_write_is_in_docs_formats() {
    let dir = std::env::temp_dir().join(format!("gridnav-formats-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut fields = BTreeSet::new();
    for args in [
        &["plan", "--case", "A1", "--json"][..],
        &["plan", "--case", "B1", "--online", "--json"],
        &["drive", "--case", "A1", "--json"],
        &["drive", "--case", "A1", "--runs", "3", "--json"],
    ] {
        keys(&serde_json::from_str(&gridnav(args, &dir)).unwrap(), &mut fields);
    }
    gridnav(&["eval", "--case", "A1", "--seeds", "2", "--out", "ev", "--quiet"], &dir);
    for file in ["summary.json", "experiment.json"] {
        let text = std::fs::read_to_string(dir.join("ev").join(file)).unwrap();
        keys(&serde_json::from_str(&text).unwrap(), &mut fields);
    }
    for file in ["runs.csv", "summary.csv"] {
        let text = std::fs::read_to_string(dir.join("ev").join(file)).unwrap();
        fields.extend(text.lines().next().unwrap().split(',').map(str::to_string));
    }
    let _ = std::fs::remove_dir_all(&dir);
    let page =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/formats.md"))
            .unwrap();
    let missing: Vec<&String> = fields.iter().filter(|f| !page.contains(&format!("`{f}`"))).collect();
    assert!(fields.len() > 80, "{} fields", fields.len());
    assert!(missing.is_empty(), "docs/formats.md does not name {missing:?}");
}
