//! The tables of deterministic results in the README and the guide (`docs/`) are the output of
//! the commands printed beside them: each sits between `<!-- generated: NAME -->` and
//! `<!-- end generated -->`, and this test runs the commands with the built binary, formats what
//! they write, and fails on any difference. `scripts/docs` writes the tables instead (`GRIDNAV_DOCS=write`).

use std::collections::BTreeMap;
use std::path::Path;

mod common;

const BEGIN: &str = "<!-- generated: ";
const END: &str = "<!-- end generated -->";

fn gridnav(args: &[&str]) -> String {
    common::gridnav_in(Path::new("."), args)
}

/// One row of an eval folder's `summary.csv`, by column name.
type Row = BTreeMap<String, String>;

/// Runs `gridnav eval ARGS --out TMP --quiet` and reads its `summary.csv`.
fn eval(args: &[&str]) -> Vec<Row> {
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("gridnav-docs-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut all: Vec<&str> = args.to_vec();
    let out = dir.to_string_lossy().into_owned();
    all.extend(["--out", &out, "--quiet"]);
    gridnav(&all);
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| header.iter().map(|h| h.to_string()).zip(l.split(',').map(str::to_string)).collect())
        .collect()
}

fn num(row: &Row, key: &str) -> f64 {
    row[key].parse().unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

/// A count and its Wilson interval in whole percent: `185/200 [88–95]`.
fn count_ci(row: &Row, count: &str, lo: &str, hi: &str) -> String {
    format!("{}/{} [{:.0}–{:.0}]", row[count], row["n"], 100.0 * num(row, lo), 100.0 * num(row, hi))
}

/// Q2: nodes A* expands on the study's cases with each heuristic the unit model admits.
fn heuristics() -> String {
    let mut t = String::from(
        "| case | cost | length m | study | chebyshev | zero (Dijkstra) |\n| --- | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for case in ["A1", "A2", "A3", "B1", "B2", "B3"] {
        let plans: Vec<serde_json::Value> = ["study", "chebyshev", "zero"]
            .iter()
            .map(|h| {
                serde_json::from_str(&gridnav(&["plan", "--case", case, "--heuristic", h, "--json"])).unwrap()
            })
            .collect();
        // Every heuristic returns the same plan's cost and length: the shortest of the least-cost.
        for p in &plans {
            assert_eq!((&p["cost"], &p["length_m"]), (&plans[0]["cost"], &plans[0]["length_m"]), "{case}");
        }
        t += &format!(
            "| {case} | {} | {:.2} | {} | {} | {} |\n",
            plans[0]["cost"].as_f64().unwrap(),
            plans[0]["length_m"].as_f64().unwrap(),
            plans[0]["expanded"],
            plans[1]["expanded"],
            plans[2]["expanded"]
        );
    }
    t
}

/// The two controllers, every case on its own grid and set A on the fine grid.
fn controllers() -> String {
    let mut t = String::from(
        "| case | cell m | mode | controller | reached [95 % CI, %] | entered inflated/occupied [CI] | s in them | entered landmark cell [CI] | s in landmark cells | left the map | time s [CI] |\n\
         | --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let own = ["--controller", "study,pursuit", "--mode", "follow,plan-while-driving", "--seeds", "200"];
    let fine = [
        "--case",
        "A1,A2,A3",
        "--cell",
        "0.1",
        "--inflate",
        "0.3",
        "--controller",
        "study,pursuit",
        "--mode",
        "follow,plan-while-driving",
        "--seeds",
        "200",
    ];
    let mut own_args = vec!["eval"];
    own_args.extend(own);
    let mut fine_args = vec!["eval"];
    fine_args.extend(fine);
    for row in eval(&own_args).iter().chain(&eval(&fine_args)) {
        t += &format!(
            "| {} | {} | {} | {} | {} | {} | {:.3} | {} | {:.3} | {} | {:.1} [{:.1}, {:.1}] |\n",
            row["case"],
            row["cell_m"],
            row["mode"],
            row["controller"],
            count_ci(row, "reached", "success_lo", "success_hi"),
            count_ci(row, "collisions", "collision_lo", "collision_hi"),
            num(row, "time_in_occupied_mean_s"),
            count_ci(row, "landmark_entries", "landmark_lo", "landmark_hi"),
            num(row, "time_in_landmark_cells_mean_s"),
            row["left_map"],
            num(row, "time_mean_s"),
            num(row, "time_lo_s"),
            num(row, "time_hi_s"),
        );
    }
    t
}

/// The study's sweep: success and mean time against noise, and collisions at 0.2.
/// The sensing radius as an axis: set B planning while driving at noise 0.2 with each
/// controller, sensing the 8 neighbours or 10 cells (1 m) around.
fn sensing() -> String {
    let rows = eval(&[
        "eval",
        "--case",
        "B1,B2,B3",
        "--controller",
        "study,pursuit",
        "--sense-radius",
        "1,10",
        "--seeds",
        "50",
    ]);
    let mut t = String::from(
        "| case | controller | sensing | reached [95 % CI, %] | time s [CI] | replans | entered inflated/occupied [CI] |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for r in &rows {
        let cells = if r["sense_radius"] == "1" {
            "1 cell".to_string()
        } else {
            format!("{} cells", r["sense_radius"])
        };
        t += &format!(
            "| {} | {} | {cells} | {} | {:.1} [{:.1}–{:.1}] | {:.1} | {} |\n",
            r["case"],
            r["controller"],
            count_ci(r, "reached", "success_lo", "success_hi"),
            num(r, "time_mean_s"),
            num(r, "time_lo_s"),
            num(r, "time_hi_s"),
            num(r, "replans_mean"),
            count_ci(r, "collisions", "collision_lo", "collision_hi"),
        );
    }
    t
}

fn sweep() -> String {
    let rows = eval(&[
        "eval",
        "--mode",
        "follow,plan-while-driving",
        "--noise",
        "0,0.05,0.1,0.2,0.3",
        "--seeds",
        "200",
    ]);
    let noises = ["0", "0.05", "0.1", "0.2", "0.3"];
    let mut t = String::from("| case | mode |");
    for n in noises {
        t += &format!(" noise {n} |");
    }
    t += " collision rate at 0.2 |\n| --- | --- |";
    t += &" ---: |".repeat(noises.len() + 1);
    t += "\n";
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &rows {
        let key = (r["case"].clone(), r["mode"].clone());
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (case, mode) in groups {
        let at = |noise: &str| {
            rows.iter()
                .find(|r| {
                    r["case"] == case && r["mode"] == mode && num(r, "noise") == noise.parse::<f64>().unwrap()
                })
                .unwrap()
        };
        t += &format!("| {case} | {mode} |");
        for n in noises {
            let r = at(n);
            let rate = 100.0 * num(r, "success_rate");
            let bound = if rate < 100.0 {
                format!(" (≥ {:.1})", 100.0 * num(r, "success_lo"))
            } else {
                String::new()
            };
            let half = (num(r, "time_hi_s") - num(r, "time_lo_s")) / 2.0;
            t += &format!(" {rate:.1} %{bound}, {:.1} ± {half:.2} s |", num(r, "time_mean_s"));
        }
        let r = at("0.2");
        t += &format!(
            " {:.1} % [{:.1}, {:.1}] |\n",
            100.0 * num(r, "collision_rate"),
            100.0 * num(r, "collision_lo"),
            100.0 * num(r, "collision_hi")
        );
    }
    t
}

fn generate(name: &str) -> String {
    match name {
        "heuristics" => heuristics(),
        "controllers" => controllers(),
        "sweep" => sweep(),
        "sensing" => sensing(),
        _ => panic!("no generator for table {name:?}"),
    }
}

/// The file with every generated block filled from its generator.
fn regenerate(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(BEGIN) {
        let line_end = at + rest[at..].find('\n').expect("a marker line") + 1;
        out.push_str(&rest[..line_end]);
        let name = rest[at + BEGIN.len()..line_end].trim_end().trim_end_matches("-->").trim();
        let end = line_end + rest[line_end..].find(END).unwrap_or_else(|| panic!("{name}: no {END}"));
        out.push_str(&generate(name));
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// The README and every page of the guide in `docs/`.
fn pages() -> Vec<std::path::PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    pages.insert(0, root.join("README.md"));
    pages
}

#[test]
fn the_docs_tables_are_what_their_commands_print() {
    let write = std::env::var("GRIDNAV_DOCS").as_deref() == Ok("write");
    let mut found = 0;
    for path in pages() {
        let text = std::fs::read_to_string(&path).unwrap();
        if !text.contains(BEGIN) {
            continue;
        }
        found += 1;
        let fresh = regenerate(&text);
        if write {
            std::fs::write(&path, &fresh).unwrap();
            continue;
        }
        if fresh != text {
            let old: Vec<&str> = text.lines().collect();
            let new: Vec<&str> = fresh.lines().collect();
            let first = old.iter().zip(&new).position(|(a, b)| a != b).unwrap_or(old.len().min(new.len()));
            panic!(
                "{}'s generated tables differ from what their commands give now (line {}):\n- {}\n+ {}\n\
                 Look at what moved, say why in the commit, then run scripts/docs.",
                path.display(),
                first + 1,
                old.get(first).unwrap_or(&""),
                new.get(first).unwrap_or(&"")
            );
        }
    }
    assert!(found > 0, "no generated tables in the README or docs/");
}

/// docs/cli.md is what the command says of its flags (`gridnav help-markdown`, from the same
/// definitions as `--help`), so the reference and the help cannot differ.
#[test]
fn the_cli_reference_is_the_commands_own() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md");
    let fresh = gridnav(&["help-markdown"]);
    if std::env::var("GRIDNAV_DOCS").as_deref() == Ok("write") {
        std::fs::write(&path, &fresh).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(text == fresh, "docs/cli.md differs from `gridnav help-markdown`: run scripts/docs");
}

#[test]
fn a_block_is_filled_between_its_markers_and_the_rest_kept() {
    let text = "a\n<!-- generated: heuristics -->\nstale\n<!-- end generated -->\nb\n";
    let fresh = regenerate(text);
    assert!(fresh.starts_with("a\n<!-- generated: heuristics -->\n| case |"), "{fresh}");
    assert!(fresh.ends_with("| B3 |") || fresh.contains("\n<!-- end generated -->\nb\n"), "{fresh}");
    assert!(!fresh.contains("stale"));
}
