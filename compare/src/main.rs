//! The `compare` command: parses the command line and hands it to
//! `compare::cli::execute`; errors become one line on stderr and an exit
//! status (2: bad input, 1: a run failed).

use clap::Parser;
use compare::cli::{execute, Cli};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut stdout = std::io::stdout().lock();
    match execute(cli, &mut stdout).map_err(|e| (e.exit_code(), anyhow::Error::new(e))) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, e)) => {
            eprintln!("error: {e}");
            ExitCode::from(code as u8)
        }
    }
}
