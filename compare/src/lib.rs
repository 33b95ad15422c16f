//! Scenarios, observables and the comparison harness of the suite.
//!
//! - [`observables`]: engine-independent measurements on snapshots and
//!   collision records (activity, packing profiles, velocities, cracks, spin
//!   order, energies);
#![warn(missing_docs)]

pub mod observables;
