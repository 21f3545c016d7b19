//! The `skyguide` command line: plan, fly and report missions from world files. The
//! commands live in `cli/`; this is the only place that turns errors into exit statuses.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::run(cli::Cli::parse()) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(cli::exit_code(&err))
        }
    }
}
