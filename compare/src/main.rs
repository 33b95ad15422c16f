//! The `compare` command: parses the command line, installs the Ctrl-C
//! handler (`compare::cli::on_interrupt`) and hands the command to
//! `compare::cli::execute`; errors become one line on stderr and an exit
//! status (2: bad input, 1: a run failed, 130: a run stopped by Ctrl-C,
//! with a line saying how to resume it).

use clap::error::ErrorKind;
use clap::Parser;
use compare::cli::{execute, Cli};
use compare::CompareError;
use std::process::ExitCode;

/// A command-line parse error as one line: clap's first line, its tip if
/// it has one, and where to find the usage (`compare run --help`).
fn parse_error_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("error: invalid command line");
    let mut first = first.strip_prefix("error: ").unwrap_or(first).to_string();
    // `... were not provided:` is followed by the list, one a line.
    if let Some(head) = first.strip_suffix(':') {
        let items: Vec<&str> = lines
            .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("tip:"))
            .collect();
        first = format!("{head}: {}", items.join(", "));
    }
    let tip = text
        .lines()
        .map(str::trim)
        .find_map(|l| l.strip_prefix("tip: "))
        .map(|t| format!("; {t}"))
        .unwrap_or_default();
    // `Usage: compare run [OPTIONS] <SCENARIO>`: the command words.
    let command: Vec<&str> = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("Usage: "))
        .map(|u| {
            u.split_whitespace()
                .take_while(|w| !w.starts_with(['[', '<', '-']))
                .collect()
        })
        .unwrap_or_default();
    let command = if command.is_empty() {
        // No usage in the message: the subcommand given, if any.
        match std::env::args().nth(1) {
            Some(a) if e.kind() != ErrorKind::InvalidSubcommand && !a.starts_with('-') => {
                format!("compare {a}")
            }
            _ => "compare".to_string(),
        }
    } else {
        command.join(" ")
    };
    format!("error: {first}{tip}; see '{command} --help'")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match e.kind() {
            // Help and version are what was asked for, on stdout.
            ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            _ => {
                eprintln!("{}", parse_error_line(&e));
                return ExitCode::from(2);
            }
        },
    };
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
