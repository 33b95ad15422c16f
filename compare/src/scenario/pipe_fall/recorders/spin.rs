//! Spin order at every sample (`spin.csv`): the spin correlation of
//! neighbouring disks and that of the contacts active since the last
//! sample, weighted by their collisions ([`crate::observables::spin`]).

use super::{Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::spin::{
    neighbour_spin_correlation, weighted_spin_correlation, PairCounter,
};
use crate::output::num;
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::opt;

#[derive(Debug, Clone, Default)]
pub struct SpinRecorder {
    /// The collisions of each pair since the last sample (the engine's
    /// listener counts them). Emptied at every sample
    /// ([`PairCounter::take`]) and checkpoints are taken at samples only,
    /// so a checkpoint has nothing to keep of it.
    pub pairs: PairCounter,
}

impl Recorder for SpinRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let c_n = neighbour_spin_correlation(s.snap, s.p.spin_tol);
        let pairs = self.pairs.take();
        let c_a = weighted_spin_correlation(s.snap, &pairs);
        m.spin_neighbour = c_n;
        m.spin_active = c_a;
        tables
            .spin
            .row([num(s.tm), opt(c_n), opt(c_a), pairs.len().to_string()])
    }
}
