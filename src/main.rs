//! The `whitted` binary: parses the command line and hands over to the library.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = whitted::cli::Args::parse();
    match whitted::cli::run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("whitted: error: {}", whitted::error_chain::chain(&err));
            ExitCode::from(err.exit_code())
        }
    }
}
