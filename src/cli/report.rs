//! `gridnav report`: the study's figures from one command.

use super::WorldArgs;
use anyhow::Result;
use gridnav::report::{StudySettings, study_figures, write_figures};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// Directory to write into (created if needed; other files in it are left alone).
    #[arg(long, value_name = "DIR", default_value = "report")]
    out: PathBuf,
}

pub fn run(a: ReportArgs) -> Result<ExitCode> {
    let world = a.world.world()?;
    let settings = StudySettings::default();
    eprintln!(
        "gridnav: planning the study's cases on {} ({} landmarks)",
        world.name,
        world.landmarks.len()
    );
    let figures = study_figures(&world, settings)?;
    for (name, _) in &figures {
        eprintln!("gridnav: figure {name}");
    }
    let written = write_figures(&a.out, &figures)?;
    eprintln!(
        "gridnav: wrote {} files into {}; open {}",
        written.len(),
        a.out.display(),
        a.out.join("q3.png").display()
    );
    Ok(ExitCode::SUCCESS)
}
