//! The `compare` command: parses the command line, installs the Ctrl-C
//! handler (`compare::cli::on_interrupt`) and hands the command to
//! `compare::cli::execute`; errors become one line on stderr and an exit
//! status (2: bad input, 1: a run failed, 130: a run stopped by Ctrl-C,
//! with a line saying how to resume it).

use clap::Parser;
use compare::cli::{execute, Cli};
use compare::CompareError;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Without the handler Ctrl-C still ends the process, only not cleanly.
    if let Err(e) = ctrlc::set_handler(compare::cli::on_interrupt) {
        eprintln!("warning: Ctrl-C will not stop runs cleanly: {e}");
    }
    let mut stdout = std::io::stdout().lock();
    match execute(cli, &mut stdout) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our output went away (`compare ... | head`): the
        // work is done, nothing to report.
        Err(CompareError::Io { source, .. }) if source.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::SUCCESS
        }
        Err(e @ CompareError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(e.exit_code() as u8)
        }
        Err(e) => {
            let code = e.exit_code() as u8;
            eprintln!("error: {}", anyhow::Error::new(e));
            ExitCode::from(code)
        }
    }
}
