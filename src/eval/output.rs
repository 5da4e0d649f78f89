//! An experiment's folder: `experiment.json` (what is run), `runs.csv` (one row per run, appended
//! in run order as runs finish, so a stopped run loses at most the runs in flight), and at the end
//! `summary.json` and `summary.csv`, written as one set. Shards write their share of the rows;
//! [`merge`] puts them together into exactly what one unsharded run writes.

use super::{Plan, RUNS_HEADER, Run, Tallied, Tally, summary_csv};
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
    /// A map experiment's start/goal pairs, listed or drawn (cases p1, p2, ...).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pairs: Vec<super::pairs::Pair>,
    groups: usize,
    runs: u64,
    shard: Option<Shard>,
}

fn meta_text(plan: &Plan, shard: Option<Shard>) -> Result<String> {
    let meta = Meta {
        experiment: plan.experiment.clone(),
        pairs: plan.pairs.clone(),
        groups: plan.groups.len(),
        runs: plan.runs_total(),
        shard,
    };
    serde_json::to_string_pretty(&meta).map(|t| t + "\n").map_err(|e| Error::Figure(e.to_string()))
}

fn usage(dir: &Path, msg: String) -> Error {
    Error::Parse(ParseError::new(dir.display().to_string(), msg))
}

/// Reads the runs in `runs.csv` that are a prefix of `wanted`, handing each to `each` in order,
/// and returns how many there were and the byte length of the good part (a row cut short, or
/// anything after it, is not).
fn read_done(plan: &Plan, path: &Path, wanted: &[u64], each: &mut dyn FnMut(Run)) -> Result<(usize, u64)> {
    use std::io::BufRead;
    let read = |error| Error::Read { path: path.to_path_buf(), error };
    let mut reader = std::io::BufReader::new(std::fs::File::open(path).map_err(read)?);
    let mut line = String::new();
    reader.read_line(&mut line).map_err(read)?;
    let mut good = 0u64;
    if line == format!("{RUNS_HEADER}\n") {
        good += line.len() as u64;
    } else if !line.ends_with('\n') && RUNS_HEADER.starts_with(line.as_str()) {
        return Ok((0, 0)); // a header cut short: start over
    } else {
        return Err(usage(path, "runs.csv does not start with gridnav's header".into()));
    }
    let mut n = 0;
    loop {
        line.clear();
        if reader.read_line(&mut line).map_err(read)? == 0 {
            break;
        }
        let Some(body) = line.strip_suffix('\n') else { break }; // the row in flight, cut short
        let Some(run) = plan.parse_row(body) else { break };
        if wanted.get(n) != Some(&run.index) {
            return Err(usage(
                path,
                format!("runs.csv holds run {} where run {:?} belongs", run.index, wanted.get(n)),
            ));
        }
        good += line.len() as u64;
        n += 1;
        each(run);
    }
    Ok((n, good))
}

/// Runs `plan` (or its `shard`) into `dir`. With `resume`, completes what a stopped run of the
/// same experiment left there, to the same bytes; without it, a folder that already holds runs is
/// an error. `progress(done, total)` hears of every finished chunk of runs. The runs are
/// summarised as they are written, not kept.
pub fn execute(
    plan: &mut Plan,
    dir: &Path,
    shard: Option<Shard>,
    resume: bool,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Tallied> {
    use rayon::prelude::*;
    let wanted: Vec<u64> = (0..plan.runs_total()).filter(|&i| shard.is_none_or(|s| s.holds(i))).collect();
    let meta = meta_text(plan, shard)?;
    let (meta_path, runs_path) = (dir.join("experiment.json"), dir.join("runs.csv"));
    let mut tally = Tally::new(plan);
    let mut done = 0;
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
        let (n, good) = read_done(plan, &runs_path, &wanted, &mut |r| tally.add(r))?;
        done = n;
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
    if done == 0 && file.metadata().map_err(io)?.len() == 0 {
        writeln!(file, "{RUNS_HEADER}").map_err(io)?;
    }
    let total = wanted.len() as u64;
    progress(done as u64, total);
    // Chunks run in parallel and are written in order: the file only ever grows by whole rows of
    // consecutive runs. A chunk holds at most 256 runs of at most 8 groups, so that at most 8
    // groups' starts are held at once (a group's start on a large map is megabytes).
    for chunk in chunks(plan, &wanted[done..], 256, 8) {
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
        done += runs.len();
        runs.into_iter().for_each(|r| tally.add(r));
        // The groups before the next run's are done with.
        plan.release_starts_before(wanted.get(done).map_or(plan.groups.len(), |&i| plan.locate(i).0));
        progress(done as u64, total);
    }
    file.sync_all().map_err(io)?;
    let tallied = tally.finish();
    write_all_atomic(
        &summary_files(plan, dir, &tallied)?.iter().map(|(p, b)| (p.as_path(), &b[..])).collect::<Vec<_>>(),
    )?;
    Ok(tallied)
}

/// `runs` cut into consecutive chunks of at most `most` runs from at most `groups` groups.
fn chunks<'a>(plan: &Plan, runs: &'a [u64], most: usize, groups: usize) -> Vec<&'a [u64]> {
    let mut out = Vec::new();
    let (mut from, mut seen, mut last) = (0, 0, usize::MAX);
    for (i, &run) in runs.iter().enumerate() {
        let g = plan.locate(run).0;
        let new_group = g != last;
        if i > from && (i - from == most || new_group && seen == groups) {
            out.push(&runs[from..i]);
            (from, seen) = (i, 0);
        }
        if new_group || seen == 0 {
            seen += 1;
            last = g;
        }
    }
    if from < runs.len() {
        out.push(&runs[from..]);
    }
    out
}

/// `summary.json`, `summary.csv` and the figures (`success`, `time`, SVG and PNG): written as one
/// set.
fn summary_files(plan: &Plan, dir: &Path, tallied: &Tallied) -> Result<Vec<(PathBuf, Vec<u8>)>> {
    let (rates, boxes) = super::figures(plan, tallied);
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "experiment": plan.experiment.name,
        "runs": tallied.runs,
        "groups": tallied.summaries,
    }))
    .map_err(|e| Error::Figure(e.to_string()))?
        + "\n";
    Ok(vec![
        (dir.join("summary.json"), json.into_bytes()),
        (dir.join("summary.csv"), summary_csv(&tallied.summaries).into_bytes()),
        (dir.join("success.svg"), rates.to_svg().into_bytes()),
        (dir.join("success.png"), rates.to_png()?),
        (dir.join("time.svg"), boxes.to_svg().into_bytes()),
        (dir.join("time.png"), boxes.to_png()?),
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
/// then holds what one unsharded run writes. The rows are streamed, a run at a time from each
/// shard in turn, and summarised as they pass; nothing is written when something is missing.
pub fn merge(plan: &Plan, dirs: &[PathBuf], out: &Path) -> Result<Tallied> {
    use std::io::BufRead;
    let mut shards = Vec::new();
    for dir in dirs {
        let meta = read_meta(dir)?;
        if meta.experiment != plan.experiment || meta.pairs != plan.pairs {
            return Err(usage(dir, "is a shard of another experiment than the first folder's".into()));
        }
        let shard = meta.shard.ok_or_else(|| usage(dir, "holds an unsharded run, not a shard".into()))?;
        shards.push((shard, dir));
    }
    let n = shards[0].0.n;
    shards.sort_by_key(|(s, _)| (s.n, s.k));
    let ks: Vec<(u64, u64)> = shards.iter().map(|(s, _)| (s.k, s.n)).collect();
    if ks != (1..=n).map(|k| (k, n)).collect::<Vec<_>>() {
        let got: Vec<String> = ks.iter().map(|(k, n)| format!("{k}/{n}")).collect();
        return Err(usage(
            out,
            format!("the shards must be 1/N ... N/N of one split, each once; got {}", got.join(", ")),
        ));
    }
    if out.join("runs.csv").exists() {
        return Err(usage(out, "already holds runs: merge into a new folder".into()));
    }
    let mut readers = Vec::new();
    for (shard, dir) in &shards {
        let path = dir.join("runs.csv");
        let mut r = std::io::BufReader::new(
            std::fs::File::open(&path).map_err(|error| Error::Read { path: path.clone(), error })?,
        );
        let mut header = String::new();
        r.read_line(&mut header).map_err(|error| Error::Read { path: path.clone(), error })?;
        if header != format!("{RUNS_HEADER}\n") {
            return Err(usage(&path, "runs.csv does not start with gridnav's header".into()));
        }
        let wanted = (0..plan.runs_total()).filter(|&i| shard.holds(i)).count() as u64;
        readers.push((r, path, *shard, wanted, 0u64));
    }
    let created = !out.exists();
    ensure_dir(out)?;
    let runs_out = out.join("runs.csv");
    let staged_runs = crate::output::staging_path(&runs_out)?;
    let result = (|| -> Result<Tallied> {
        let write = |error| Error::Write { path: runs_out.clone(), error };
        let mut w = std::io::BufWriter::new(std::fs::File::create(&staged_runs).map_err(write)?);
        writeln!(w, "{RUNS_HEADER}").map_err(write)?;
        let mut tally = Tally::new(plan);
        let mut line = String::new();
        let incomplete = |shard: Shard, dir: &Path, have: u64, wanted: u64| {
            usage(
                dir,
                format!(
                    "shard {}/{} is incomplete: {have} of its {wanted} runs (finish it with --resume)",
                    shard.k, shard.n
                ),
            )
        };
        for i in 0..plan.runs_total() {
            let (r, path, shard, wanted, have) = &mut readers[(i % n) as usize];
            line.clear();
            r.read_line(&mut line).map_err(|error| Error::Read { path: path.clone(), error })?;
            let dir = path.parent().unwrap_or(Path::new("."));
            let Some(body) = line.strip_suffix('\n') else {
                return Err(incomplete(*shard, dir, *have, *wanted));
            };
            let Some(run) = plan.parse_row(body) else {
                return Err(incomplete(*shard, dir, *have, *wanted));
            };
            if run.index != i {
                return Err(usage(path, format!("runs.csv holds run {} where run {i} belongs", run.index)));
            }
            *have += 1;
            w.write_all(line.as_bytes()).map_err(write)?;
            tally.add(run);
        }
        for (r, path, ..) in &mut readers {
            line.clear();
            if r.read_line(&mut line).map_err(|error| Error::Read { path: path.clone(), error })? > 0 {
                return Err(usage(path, "runs.csv holds rows beyond its shard's runs".into()));
            }
        }
        w.into_inner().map_err(|e| write(e.into_error()))?.sync_all().map_err(write)?;
        Ok(tally.finish())
    })();
    let tallied = match result {
        Ok(t) => t,
        Err(e) => {
            let _ = std::fs::remove_file(&staged_runs);
            if created {
                let _ = std::fs::remove_dir(out);
            }
            return Err(e);
        }
    };
    let meta = meta_text(plan, None)?;
    let mut files = summary_files(plan, out, &tallied)?;
    files.push((out.join("experiment.json"), meta.into_bytes()));
    let mut staged: Vec<(PathBuf, &Path)> = vec![(staged_runs.clone(), runs_out.as_path())];
    for (path, bytes) in &files {
        let tmp = crate::output::staging_path(path)?;
        if let Err(error) = std::fs::write(&tmp, bytes).and_then(|_| std::fs::File::open(&tmp)?.sync_all()) {
            crate::output::discard(&staged);
            let _ = std::fs::remove_file(&tmp);
            return Err(Error::Write { path: path.clone(), error });
        }
        staged.push((tmp, path.as_path()));
    }
    crate::output::commit(&staged)?;
    Ok(tallied)
}
