//! `gridnav report` (the whole study, figures and tables) and `gridnav compare` (the
//! coarse-versus-fine table alone).

use super::WorldArgs;
use anyhow::Result;
use gridnav::report::{ComparisonRow, StudySettings, comparison_csv, grid_comparison, write_study};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    #[command(flatten)]
    world: WorldArgs,
    #[command(flatten)]
    batch: BatchArgs,
    /// Directory to write into (created if needed; other files in it are left alone).
    #[arg(long, value_name = "DIR", default_value = "report")]
    out: PathBuf,
}

/// Seeds of the runs.
#[derive(clap::Args, Debug)]
pub struct BatchArgs {
    /// Seed of the runs shown in figures; batches use SEED .. SEED + RUNS.
    #[arg(long, default_value_t = StudySettings::default().seed)]
    seed: u64,
    /// Seeds per case and grid in the coarse-versus-fine table.
    #[arg(long, default_value_t = StudySettings::default().runs, value_parser = clap::value_parser!(u64).range(1..))]
    runs: u64,
}

impl BatchArgs {
    fn settings(&self) -> StudySettings {
        StudySettings { seed: self.seed, runs: self.runs, ..StudySettings::default() }
    }
}

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    world: WorldArgs,
    #[command(flatten)]
    batch: BatchArgs,
    /// Print CSV instead of a text table.
    #[arg(long)]
    csv: bool,
}

pub fn run(a: ReportArgs) -> Result<ExitCode> {
    let world = a.world.world()?;
    let settings = a.batch.settings();
    eprintln!(
        "gridnav: the study on {} ({} landmarks), seed {}",
        world.name,
        world.landmarks.len(),
        settings.seed
    );
    let progress = |msg: &str| eprintln!("gridnav: {msg}");
    let written = write_study(&world, settings, &a.out, &progress)?;
    eprintln!(
        "gridnav: wrote {} files into {}; open {}",
        written.len(),
        a.out.display(),
        a.out.join("index.html").display()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn compare(a: CompareArgs) -> Result<ExitCode> {
    let world = a.world.world()?;
    let rows = grid_comparison(&world, a.batch.settings())?;
    if a.csv {
        print!("{}", comparison_csv(&rows));
    } else {
        print!("{}", comparison_table(&rows));
    }
    Ok(ExitCode::SUCCESS)
}

/// The table for people: mean ± sd per metric.
pub fn comparison_table(rows: &[ComparisonRow]) -> String {
    let pm = |s: &Option<gridnav::sim::Stat>| {
        s.map_or("n/a".to_string(), |s| format!("{:.2} ± {:.2}", s.mean, s.sd))
    };
    let mut out = format!(
        "{:<5} {:<7} {:>8} {:>14} {:>14} {:>16} {:>14} {:>14} {:>14}\n",
        "case",
        "grid",
        "reached",
        "time [s]",
        "distance [m]",
        "clearance [m]",
        "in obst. [s]",
        "< 0.3 m [s]",
        "replans"
    );
    for r in rows {
        let m = &r.summary;
        out.push_str(&format!(
            "{:<5} {:<7} {:>8} {:>14} {:>14} {:>16} {:>14} {:>14} {:>14}\n",
            r.case,
            r.grid,
            format!("{}/{}", m.reached, m.runs),
            pm(&m.time_s),
            pm(&m.distance_m),
            pm(&m.min_clearance_m),
            pm(&m.time_in_occupied_s),
            pm(&m.time_near_landmarks_s),
            pm(&m.replans)
        ));
    }
    out
}
