//! The `compare` command: parses the command line and hands it to
//! `compare::cli::execute`; errors become one line on stderr and an exit
//! status (2: bad input, 1: a run failed).

use clap::Parser;
use compare::cli::{execute, Cli};
use compare::CompareError;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut stdout = std::io::stdout().lock();
    match execute(cli, &mut stdout) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our output went away (`compare ... | head`): the
        // work is done, nothing to report.
        Err(CompareError::Io { source, .. }) if source.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::SUCCESS
        }
        Err(e) => {
            let code = e.exit_code() as u8;
            eprintln!("error: {}", anyhow::Error::new(e));
            ExitCode::from(code)
        }
    }
}
