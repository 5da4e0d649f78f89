//! `gridnav report` (the whole study, figures and tables) and `gridnav compare` (the
//! coarse-versus-fine table alone).

use super::WorldArgs;
use anyhow::Result;
use gridnav::report::{ComparisonRow, StudySettings, comparison_csv, grid_comparison};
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
    /// The recorded ds1 log's folder (ds1_Control.dat, ds1_Measurement.dat, ds1_Barcodes.dat;
    /// from the UTIAS MRCLAM dataset): Q12 then runs dead reckoning, the EKF and the particle
    /// filter over it. Without it Q12 says how to add it.
    #[arg(long, value_name = "DIR")]
    ds1_log: Option<PathBuf>,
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
    for case in world.cases.iter().filter(|c| !c.name.starts_with(['A', 'B'])) {
        progress(&format!(
            "case {:?} is in neither set A nor set B (the cases whose names start with A or B): the study leaves it out",
            case.name
        ));
    }
    let log = match &a.ds1_log {
        Some(dir) => Some(gridnav::world::mrclam_log::Log::load(
            &dir.join("ds1_Control.dat"),
            &dir.join("ds1_Measurement.dat"),
            &dir.join("ds1_Barcodes.dat"),
            &world.landmarks,
        )?),
        None => None,
    };
    let written = gridnav::report::write_study_with_log(&world, settings, log.as_ref(), &a.out, &progress)?;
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

/// The table for people: means with their 95 % intervals.
pub fn comparison_table(rows: &[ComparisonRow]) -> String {
    let ci = |s: &Option<gridnav::eval::stats::Spread>| {
        s.map_or("n/a".to_string(), |s| format!("{:.2} [{:.2}, {:.2}]", s.mean, s.ci[0], s.ci[1]))
    };
    let mean =
        |s: &Option<gridnav::eval::stats::Spread>| s.map_or("n/a".to_string(), |s| format!("{:.2}", s.mean));
    let mut out = format!(
        "{:<5} {:<7} {:>8} {:>22} {:>22} {:>14} {:>14} {:>12} {:>8}\n",
        "case",
        "grid",
        "reached",
        "time [s]",
        "distance [m]",
        "clear. p50 [m]",
        "in obst. [s]",
        "< 0.3 m [s]",
        "replans"
    );
    for r in rows {
        let m = &r.summary;
        out.push_str(&format!(
            "{:<5} {:<7} {:>8} {:>22} {:>22} {:>14.3} {:>14} {:>12} {:>8}\n",
            r.case,
            r.grid,
            format!("{}/{}", m.reached, m.n),
            ci(&m.time_s),
            ci(&m.distance_m),
            m.clearance_p50_m,
            mean(&m.time_in_occupied_s),
            mean(&m.time_near_obstacles_s),
            mean(&m.replans)
        ));
    }
    out
}
