//! Scenarios, observables and the comparison harness of the suite.
//!
//! - [`observables`]: engine-independent measurements on
//!   [`scene::Snapshot`]s and [`scene::CollisionRecord`]s (activity, packing
//!   profiles, velocities, cracks, spin order, energies);
//! - [`render`]: PNG figures (the seed paper's Fig. 1, space-time pictures);
//! - [`export`]: frames for ParaView (VTK) and OVITO (extended XYZ);
//! - [`output`]: the atomic writer every file goes through, and CSV files
//!   that carry every parameter of their run;
//! - [`checkpoint`]: checkpoint files, to resume a run bit for bit;
//! - [`params`]: `key=value` parameter tables with units and ranges;
//! - [`scenario`]: the experiments (`pipe-fall`: docs/model.md section 5);
//! - [`sweep`]: parameter grids run in parallel;
//! - [`harness`]: ED/DEM/analytic series, discrepancy metrics, tables,
//!   plots and JSON;
//! - [`converge`]: the convergence study (scenarios at shrinking DEM
//!   contact durations);
//! - [`cli`]: the `compare` command line.
#![warn(missing_docs)]

pub mod checkpoint;
pub mod cli;
pub mod converge;
pub mod error;
pub mod export;
pub mod harness;
pub mod observables;
pub mod output;
pub mod params;
pub mod render;
pub mod scenario;
pub mod sweep;

pub use error::CompareError;
