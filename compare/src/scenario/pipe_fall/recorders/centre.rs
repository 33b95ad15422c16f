//! The centre of mass against free fall and the mean `v_y` of the wall and
//! centre layers at every sample (`centre.csv`).

use super::{Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::velocity::{centre_of_mass, free_fall, layer_velocities};
use crate::output::num;
use crate::scenario::pipe_fall::outputs::Tables;

#[derive(Debug, Clone, Default)]
pub struct CentreRecorder {
    /// Centre-of-mass height, m, and velocity, m/s, at t = 0: the start of
    /// the free fall it is compared with.
    pub cm0: (f64, f64),
}

impl Recorder for CentreRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let (y_cm, vy_cm) = centre_of_mass(s.snap);
        if s.t == 0.0 {
            self.cm0 = (y_cm, vy_cm);
        }
        let (y_free, vy_free) = free_fall(self.cm0.0, self.cm0.1, s.setup.g.y, s.t);
        let (vy_wall, vy_centre) = layer_velocities(s.snap, &s.setup.pipe, s.setup.d0);
        m.lag_mm = (y_cm - y_free) * 1e3;
        m.vy_wall = vy_wall;
        m.vy_centre = vy_centre;
        tables.centre.row([
            num(s.tm),
            num(y_cm * 1e3),
            num(y_free * 1e3),
            num((y_cm - y_free) * 1e3),
            num(vy_cm),
            num(vy_free),
            num(vy_wall),
            num(vy_centre),
        ])
    }
}
