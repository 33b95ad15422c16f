//! The `compare` command line's arguments, as clap derives them.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Event-driven granular simulations and their comparison with a soft-sphere
/// reference.
#[derive(Debug, Parser)]
#[command(name = "compare", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scenario with its defaults, overridden by a scenario file and
    /// then by --set.
    Run {
        /// Scenario name (see `compare list`), or a scenario file
        /// `path/to/file.toml` (`scenario = "name"` plus parameters).
        scenario: String,
        /// Override a parameter (repeatable); see `compare params SCENARIO`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output folder [default: out/SCENARIO].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print one JSON object (metrics, parameters, seed, versions, final
        /// values) on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Show the table's values at this x (in each series' x unit)
        /// instead of each curve's last value.
        #[arg(long, value_name = "X")]
        at: Option<f64>,
        /// Also write every sample as VTK for ParaView: OUT/vtk/disks.pvd
        /// and one .vtu per frame, with walls.vtu (pipe-fall only).
        #[arg(long)]
        vtk: bool,
        /// Also write every sample as extended XYZ for OVITO:
        /// OUT/xyz/disks_NNNNNN.xyz (pipe-fall only).
        #[arg(long)]
        dump: bool,
        /// Write OUT/checkpoint.bin (and the CSV tables so far) at the first
        /// sample after every T ms of simulated time; `compare resume OUT`
        /// goes on from it (pipe-fall only).
        #[arg(long, value_name = "T")]
        checkpoint_every: Option<f64>,
        /// Stop with exit status 130 after writing this many checkpoints, as
        /// if interrupted (for tests of resume).
        #[arg(long, value_name = "N", hide = true)]
        stop_after_checkpoint: Option<usize>,
    },
    /// Go on with an interrupted pipe-fall run from DIR/checkpoint.bin, to
    /// its end; the outputs are those of an uninterrupted run.
    Resume {
        /// The run's output folder.
        dir: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Show the table's values at this x instead of each curve's last
        /// value.
        #[arg(long, value_name = "X")]
        at: Option<f64>,
        /// Stop with exit status 130 after writing this many checkpoints (for
        /// tests of resume).
        #[arg(long, value_name = "N", hide = true)]
        stop_after_checkpoint: Option<usize>,
    },
    /// Run a comparison scenario at shrinking DEM contact durations and fit
    /// the order of the ED/DEM discrepancy.
    Converge {
        /// Scenario name (see `compare list`), or a scenario file.
        scenario: String,
        /// DEM contact durations, s, e.g. 1e-5,1e-6,1e-7.
        #[arg(
            long = "tc",
            value_name = "T1,T2,...",
            value_delimiter = ',',
            required = true
        )]
        tc: Vec<f64>,
        /// Override a parameter for every run (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// The metric shown in the table (max_rel_err, max_abs_err, l2,
        /// final_rel_err, final_abs_err); --json has them all.
        #[arg(long, default_value = "max_abs_err")]
        metric: String,
        /// Output folder [default: out/SCENARIO-converge].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Run a scenario over a grid of parameters, in parallel.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep {
        /// `merge DIR`: build DIR/summary.csv from the points that have run.
        #[command(subcommand)]
        merge: Option<SweepMerge>,
        /// Scenario name (see `compare list`).
        #[arg(required = true)]
        scenario: Option<String>,
        /// A grid axis KEY=V1,V2,... (repeatable; the grid is their product).
        #[arg(long = "grid", value_name = "KEY=V1,V2,...", required = true)]
        grid: Vec<String>,
        /// Print the grid's points (number, folder, settings), run nothing.
        #[arg(long, conflicts_with_all = ["point", "shard"])]
        list: bool,
        /// Run point I alone (from 0; see --list), for one job of a job
        /// array; `compare sweep merge OUT` then builds the summary.
        #[arg(long, value_name = "I", conflicts_with = "shard")]
        point: Option<usize>,
        /// Run share K of N (from 0): the points K, K + N, K + 2N, ...; for
        /// one job of an array of N.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Override a parameter for every point (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output folder [default: out/SCENARIO-sweep].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// List the scenarios.
    List,
    /// List a scenario's parameters: key, unit, default, allowed values.
    Params {
        /// Scenario name.
        scenario: String,
    },
}

/// `compare sweep merge DIR`.
#[derive(Debug, Subcommand)]
pub enum SweepMerge {
    /// Build DIR/summary.csv from the points of the sweep in DIR that have
    /// finished (run by one process, or by the jobs of an array), and name
    /// the missing ones (exit status 1 while any is missing).
    Merge {
        /// The sweep's folder (its --out).
        dir: PathBuf,
    },
}
