//! The `gridnav` command: a thin layer over the library. `main` maps `run(parse())` to an exit
//! code: 0 done, 1 an I/O or internal failure, 2 bad input, 3 no path.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Args::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("gridnav: error: {e:#}");
            ExitCode::from(cli::exit_code(&e))
        }
    }
}
