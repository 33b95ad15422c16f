//! The packing-fraction profile over the height at every sample
//! (`packing.csv`) and the core's packing fraction; at the end, the
//! space-time picture of the profiles (`packing.png`).

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::profile::{core_fraction, packing_profile};
use crate::output::num;
use crate::render::spacetime::SpaceTime;
use crate::scenario::pipe_fall::figures;
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::PipeFallResult;

/// The space-time series of the profiles.
#[derive(Debug, Clone, Default)]
pub struct PackingRecorder {
    /// Sample times, s.
    pub times: Vec<f64>,
    /// The profile at each, per slice.
    pub values: Vec<Vec<f64>>,
}

impl Recorder for PackingRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let (pipe, slices) = (&s.setup.pipe, &s.setup.slices);
        let phi = packing_profile(s.snap, pipe, slices);
        for (k, &f) in phi.iter().enumerate() {
            tables
                .packing
                .row([num(s.tm), num(slices.centre(k) * 1e3), num(f)])?;
        }
        self.times.push(s.t);
        self.values.push(phi.clone());
        m.phi = phi;
        m.phi_core = core_fraction(s.snap, pipe);
        Ok(())
    }

    fn finish(&self, end: &End<'_>, _result: &mut PipeFallResult) -> Result<(), CompareError> {
        let slices = &end.setup.slices;
        let space_time = SpaceTime {
            times: self.times.clone(),
            y0: slices.y0,
            dy: slices.dy,
            values: self.values.clone(),
        };
        figures::write_packing(
            &space_time,
            end.p,
            slices.n,
            end.setup.t_end,
            &end.out.join("packing.png"),
        )
    }
}
