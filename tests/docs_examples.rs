//! The example commands of the README and of every page of the guide run: each `gridnav ...` line
//! of their `sh` blocks (with its `\` continuations, and the `R=` and `M=` folders they set) is
//! run with the built binary in a fresh folder, and must exit 0; one that prints JSON must print
//! JSON; and what each prints is pinned as a snapshot (`tests/snapshots/docs_examples__*`). A bare Moving AI map name (`arena.map`) is read from ../shared/bench/movingai. Commands
//! that read ../shared say plainly that they did not run where it is absent, and fail in CI, which
//! has it. Not run, and said so: the benchmarks (`gridnav bench`, timings of minutes) and lines
//! that need a cluster's variables (`${SLURM_...}`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The commands of a page's `sh` blocks, joined across `\`, with the variables set before them.
fn commands(text: &str) -> Vec<(Vec<(String, String)>, String)> {
    let mut out = Vec::new();
    let mut vars: Vec<(String, String)> = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    for line in text.lines() {
        if line.starts_with("```") {
            in_sh = !in_sh && line.trim() == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let code = line.split("  #").next().unwrap_or("").trim_end();
        let code = code.trim_start();
        if !pending.is_empty() {
            pending.push(' ');
            pending.push_str(code.trim_end_matches('\\').trim());
            if !code.ends_with('\\') {
                out.push((vars.clone(), std::mem::take(&mut pending)));
            }
            continue;
        }
        if let Some((name, value)) =
            code.split_once('=').filter(|(n, _)| n.chars().all(|c| c.is_ascii_uppercase()))
        {
            vars.retain(|(n, _)| n != name);
            vars.push((name.to_string(), value.split_whitespace().next().unwrap_or("").to_string()));
        } else if code.starts_with("gridnav ") {
            if code.ends_with('\\') {
                pending = code.trim_end_matches('\\').trim().to_string();
            } else {
                out.push((vars.clone(), code.to_string()));
            }
        }
    }
    out
}

/// The words of a command line, its variables expanded, `../shared` and `scenarios/` resolved
/// from the repository.
fn words(vars: &[(String, String)], line: &str, root: &Path) -> Vec<String> {
    let mut line = line.to_string();
    for (name, value) in vars {
        line = line.replace(&format!("${name}"), value);
    }
    line.split_whitespace()
        .skip(1)
        .map(|w| {
            let w = w.replace("../shared", &root.join("../shared").to_string_lossy());
            if w.starts_with("scenarios/") { root.join(&w).to_string_lossy().into_owned() } else { w }
        })
        .collect()
}

fn run_page(page: &str) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join(page)).unwrap();
    let shared = root.join("../shared").exists();
    let mut ran = 0;
    for (k, (vars, line)) in commands(&text).into_iter().enumerate() {
        let mut args = words(&vars, &line, root);
        for a in &mut args {
            // A file the user downloads from the dataset; ../shared holds one.
            if a == "ds1_Landmark_Groundtruth.dat" {
                *a = root
                    .join("../shared/data/ds1/ds1_Landmark_Groundtruth.dat")
                    .to_string_lossy()
                    .into_owned();
            }
        }
        if line.starts_with("gridnav bench") || line.contains("${") {
            eprintln!("{page}: not run (a benchmark, or a cluster's variables): {line}");
            continue;
        }
        for a in &mut args {
            if a.ends_with(".map") && !a.contains('/') {
                *a = root.join("../shared/bench/movingai").join(&*a).to_string_lossy().into_owned();
            }
        }
        let needs_shared = args.iter().any(|a| a.contains("../shared"));
        if needs_shared && !shared {
            assert!(std::env::var("CI").is_err(), "{page}: ../shared is missing in CI: {line}");
            eprintln!("{page}: not run, ../shared is absent: {line}");
            continue;
        }
        let tag = page.replace(['/', '.'], "_");
        let dir: PathBuf =
            std::env::temp_dir().join(format!("gridnav-example-{}-{tag}-{k}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // A command that writes one of the guide's figures writes into docs/ there.
        std::fs::create_dir_all(dir.join("docs")).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_gridnav")).args(&args).current_dir(&dir).output().unwrap();
        assert!(
            out.status.success(),
            "{page}: `{line}` exited {:?}:\n{}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        if args.iter().any(|a| a == "--json") {
            assert!(
                serde_json::from_str::<serde_json::Value>(&text).is_ok(),
                "{page}: `{line}` printed no JSON"
            );
        }
        // What it prints is deterministic (no example here times anything): pinned, with the
        // machine's folders taken out, and reviewed like code when it moves.
        let text = text.replace(&*root.to_string_lossy(), "<repo>").replace(&*dir.to_string_lossy(), "<dir>");
        insta::with_settings!({ description => line.clone(), omit_expression => true }, {
            insta::assert_snapshot!(format!("{tag}-{k}"), text);
        });
        let _ = std::fs::remove_dir_all(&dir);
        ran += 1;
    }
    ran
}

#[test]
fn the_readme_examples_run() {
    assert!(run_page("README.md") >= 6);
}

#[test]
fn the_guide_index_examples_run() {
    assert!(run_page("docs/README.md") >= 6);
}

#[test]
fn the_guide_pages_examples_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    let mut pages: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md") && n != "README.md")
        .collect();
    pages.sort();
    let ran: usize = pages.iter().map(|p| run_page(&format!("docs/{p}"))).sum();
    assert!(ran >= 5, "{ran} commands ran");
}

#[test]
fn commands_are_read_across_continuations_with_their_folders() {
    let text = "```sh\nR=../x  # a folder\ngridnav plan --case A1 \\\n    --json   # a comment\n```\n```python\ngridnav no\n```\n";
    let c = commands(text);
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].1, "gridnav plan --case A1 --json");
    assert_eq!(c[0].0, [("R".to_string(), "../x".to_string())]);
}
