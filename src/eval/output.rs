//! An experiment's folder: `experiment.json` (what is run), `runs.csv` (one row per run, appended
//! in run order as runs finish, so a stopped run loses at most the runs in flight), and at the end
//! `summary.json` and `summary.csv`, written as one set. Shards write their share of the rows;
//! [`merge`] puts them together into exactly what one unsharded run writes.

use super::{Plan, RUNS_HEADER, Run, summarise, summary_csv};
use crate::error::{Error, ParseError, Result};
use crate::output::{ensure_dir, write_all_atomic, write_atomic};
use crate::plan::online::PlannerPool;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Run `k` of every `n` (1-based `k`): the runs whose index is `k - 1` modulo `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(s: &str) -> std::result::Result<Shard, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("expected K/N (e.g. 2/8), got `{s}`"))?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| format!("`{k}` is not a whole number"))?,
            n.trim().parse().map_err(|_| format!("`{n}` is not a whole number"))?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(format!("a shard K/N needs 1 <= K <= N, got {k}/{n}"));
        }
        Ok(Shard { k, n })
    }

    fn holds(&self, index: u64) -> bool {
        index % self.n == self.k - 1
    }
}

/// What `experiment.json` holds: the experiment, the counts, and the shard (if any).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Meta {
    experiment: super::Experiment,
    groups: usize,
    runs: u64,
    shard: Option<Shard>,
}

fn meta_text(plan: &Plan, shard: Option<Shard>) -> Result<String> {
    let meta = Meta {
        experiment: plan.experiment.clone(),
        groups: plan.groups.len(),
        runs: plan.runs_total(),
        shard,
    };
    serde_json::to_string_pretty(&meta).map(|t| t + "\n").map_err(|e| Error::Figure(e.to_string()))
}

fn usage(dir: &Path, msg: String) -> Error {
    Error::Parse(ParseError::new(dir.display().to_string(), msg))
}

/// The runs already in `runs.csv` (a prefix of `wanted`), and the byte length of the good part.
fn read_done(plan: &Plan, path: &Path, wanted: &[u64]) -> Result<(Vec<Run>, u64)> {
    let text =
        std::fs::read_to_string(path).map_err(|error| Error::Read { path: path.to_path_buf(), error })?;
    let mut done = Vec::new();
    let mut good = 0usize;
    let mut lines = text.split_inclusive('\n');
    match lines.next() {
        Some(h) if h == format!("{RUNS_HEADER}\n") => good += h.len(),
        Some(h) if !h.ends_with('\n') => {} // a header cut short: start over
        _ => return Err(usage(path, "runs.csv does not start with gridnav's header".into())),
    }
    for line in lines {
        let Some(body) = line.strip_suffix('\n') else { break }; // the row in flight, cut short
        let Some(run) = plan.parse_row(body) else { break };
        if wanted.get(done.len()) != Some(&run.index) {
            return Err(usage(
                path,
                format!("runs.csv holds run {} where run {:?} belongs", run.index, wanted.get(done.len())),
            ));
        }
        good += line.len();
        done.push(run);
    }
    Ok((done, good as u64))
}

/// Runs `plan` (or its `shard`) into `dir`. With `resume`, completes what a stopped run of the
/// same experiment left there, to the same bytes; without it, a folder that already holds runs is
/// an error. `progress(done, total)` hears of every finished chunk of runs.
pub fn execute(
    plan: &Plan,
    dir: &Path,
    shard: Option<Shard>,
    resume: bool,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Vec<Run>> {
    use rayon::prelude::*;
    let wanted: Vec<u64> = (0..plan.runs_total()).filter(|&i| shard.is_none_or(|s| s.holds(i))).collect();
    let meta = meta_text(plan, shard)?;
    let (meta_path, runs_path) = (dir.join("experiment.json"), dir.join("runs.csv"));
    let mut done = Vec::new();
    if runs_path.exists() {
        if !resume {
            return Err(usage(
                dir,
                "holds runs of an earlier run: pass --resume to complete it, or choose another --out".into(),
            ));
        }
        let old = std::fs::read_to_string(&meta_path).unwrap_or_default();
        if old != meta {
            return Err(usage(
                dir,
                "holds the runs of another experiment (its experiment.json differs): nothing was changed"
                    .into(),
            ));
        }
        let (runs, good) = read_done(plan, &runs_path, &wanted)?;
        done = runs;
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(&runs_path)
            .map_err(|error| Error::Write { path: runs_path.clone(), error })?;
        f.set_len(good).map_err(|error| Error::Write { path: runs_path.clone(), error })?;
    } else {
        ensure_dir(dir)?;
        write_atomic(&meta_path, meta.as_bytes())?;
    }
    let io = |error| Error::Write { path: runs_path.clone(), error };
    let mut file = std::fs::OpenOptions::new().create(true).append(true).open(&runs_path).map_err(io)?;
    if done.is_empty() && file.metadata().map_err(io)?.len() == 0 {
        writeln!(file, "{RUNS_HEADER}").map_err(io)?;
    }
    let total = wanted.len() as u64;
    progress(done.len() as u64, total);
    // Chunks run in parallel and are written in order: the file only ever grows by whole rows of
    // consecutive runs.
    const CHUNK: usize = 256;
    for chunk in wanted[done.len()..].chunks(CHUNK) {
        let runs: Vec<Run> = chunk
            .par_iter()
            .map_init(PlannerPool::default, |pool, &i| plan.run_with(i, pool))
            .collect::<Result<_>>()?;
        let mut text = String::with_capacity(runs.len() * 200);
        for r in &runs {
            text.push_str(&plan.row(r));
            text.push('\n');
        }
        file.write_all(text.as_bytes()).map_err(io)?;
        file.flush().map_err(io)?;
        done.extend(runs);
        progress(done.len() as u64, total);
    }
    file.sync_all().map_err(io)?;
    write_summaries(plan, dir, &done)?;
    Ok(done)
}

/// `summary.json`, `summary.csv` and the figures (`success`, `time`, SVG and PNG), all or none.
fn write_summaries(plan: &Plan, dir: &Path, runs: &[Run]) -> Result<()> {
    let summaries = summarise(plan, runs);
    let (rates, boxes) = super::figures(plan, runs, &summaries);
    let (rates_svg, boxes_svg) = (rates.to_svg(), boxes.to_svg());
    let (rates_png, boxes_png) = (rates.to_png()?, boxes.to_png()?);
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "experiment": plan.experiment.name,
        "runs": runs.len(),
        "groups": summaries,
    }))
    .map_err(|e| Error::Figure(e.to_string()))?
        + "\n";
    let csv = summary_csv(&summaries);
    write_all_atomic(&[
        (&dir.join("summary.json"), json.as_bytes()),
        (&dir.join("summary.csv"), csv.as_bytes()),
        (&dir.join("success.svg"), rates_svg.as_bytes()),
        (&dir.join("success.png"), &rates_png),
        (&dir.join("time.svg"), boxes_svg.as_bytes()),
        (&dir.join("time.png"), &boxes_png),
    ])
}

/// Reads a folder's `experiment.json`.
fn read_meta(dir: &Path) -> Result<Meta> {
    let path = dir.join("experiment.json");
    let text = std::fs::read_to_string(&path).map_err(|error| Error::Read { path: path.clone(), error })?;
    serde_json::from_str(&text).map_err(|e| usage(&path, format!("not an experiment.json of gridnav: {e}")))
}

/// The experiment the shard folders `dirs` were run from (all the same one, or an error).
pub fn merged_experiment(dirs: &[PathBuf]) -> Result<super::Experiment> {
    let first =
        dirs.first().ok_or_else(|| usage(Path::new("merge"), "give the shard folders to merge".into()))?;
    Ok(read_meta(first)?.experiment)
}

/// Merges shard folders into `out`: every shard of one experiment, each complete, and `out`
/// then holds what one unsharded run writes. Nothing is written when something is missing.
pub fn merge(plan: &Plan, dirs: &[PathBuf], out: &Path) -> Result<Vec<Run>> {
    let mut shards = Vec::new();
    let mut runs = Vec::new();
    for dir in dirs {
        let meta = read_meta(dir)?;
        if meta.experiment != plan.experiment {
            return Err(usage(dir, "is a shard of another experiment than the first folder's".into()));
        }
        let shard = meta.shard.ok_or_else(|| usage(dir, "holds an unsharded run, not a shard".into()))?;
        let wanted: Vec<u64> = (0..plan.runs_total()).filter(|&i| shard.holds(i)).collect();
        let (done, _) = read_done(plan, &dir.join("runs.csv"), &wanted)?;
        if done.len() != wanted.len() {
            return Err(usage(
                dir,
                format!(
                    "shard {}/{} is incomplete: {} of its {} runs (finish it with --resume)",
                    shard.k,
                    shard.n,
                    done.len(),
                    wanted.len()
                ),
            ));
        }
        shards.push(shard);
        runs.extend(done);
    }
    let n = shards[0].n;
    let mut ks: Vec<u64> = shards.iter().map(|s| s.k).collect();
    ks.sort_unstable();
    if shards.iter().any(|s| s.n != n) || ks != (1..=n).collect::<Vec<_>>() {
        let got: Vec<String> = shards.iter().map(|s| format!("{}/{}", s.k, s.n)).collect();
        return Err(usage(
            out,
            format!("the shards must be 1/N ... N/N of one split, each once; got {}", got.join(", ")),
        ));
    }
    if out.join("runs.csv").exists() {
        return Err(usage(out, "already holds runs: merge into a new folder".into()));
    }
    runs.sort_by_key(|r| r.index);
    ensure_dir(out)?;
    let mut text = format!("{RUNS_HEADER}\n");
    for r in &runs {
        text.push_str(&plan.row(r));
        text.push('\n');
    }
    let meta = meta_text(plan, None)?;
    write_all_atomic(&[
        (&out.join("experiment.json"), meta.as_bytes()),
        (&out.join("runs.csv"), text.as_bytes()),
    ])?;
    write_summaries(plan, out, &runs)?;
    Ok(runs)
}
