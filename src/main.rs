//! The `whitted` binary: parses the command line and hands over to the library.

use clap::Parser;
use std::error::Error;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = whitted::cli::Args::parse();
    match whitted::cli::run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let code = err.exit_code();
            eprintln!("whitted: error: {}", chain(&err));
            ExitCode::from(code)
        }
    }
}

/// `err` and each error beneath it, outermost first, joined by ": ".
fn chain(err: &(dyn Error + 'static)) -> String {
    std::iter::successors(Some(err), |&e| e.source())
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join(": ")
}
