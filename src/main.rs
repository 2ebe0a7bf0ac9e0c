//! `crab`: parse the command line, run, and turn the outcome into an exit status.

use std::process::ExitCode;

use clap::Parser;
use tractor_crab::cli::{self, Cli};

fn main() -> ExitCode {
    // clap exits with status 2 on bad usage, 0 for --help and --version.
    let args = Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!(
                "crab: {}",
                tractor_crab::suggest::clip_quoted(&format!("{e:#}"))
            );
            ExitCode::from(2)
        }
    }
}
