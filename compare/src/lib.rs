//! Scenarios, observables and the comparison harness of the suite.
//!
//! - [`observables`]: engine-independent measurements on snapshots and
//!   collision records (activity, packing profiles, velocities, cracks, spin
//!   order, energies);
#![warn(missing_docs)]

pub mod error;
pub mod observables;
pub mod render;

pub use error::CompareError;
pub mod output;
pub mod params;
