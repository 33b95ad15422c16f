//! The stress profile over the height (`stress.csv`, phase `fall`): at
//! `t = 0` the dynamic preparation's last profile (the pile as it was when
//! the bottom went, with its errors), after it the stress of the collisions
//! since the last sample ([`crate::observables::stress`]); at the end the
//! space-time picture of `sigma_yy` (`stress.png`) and the hydrostatic
//! balance at `t = 0` (`hydrostatic.png`, dynamic preparation only),
//! `docs/pipe-fall.md`, "The stress in the pile".

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::stress::{SliceStress, StressProfile};
use crate::render::spacetime::SpaceTime;
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::PipeFallResult;
use crate::scenario::pipe_fall::{figures, prep};

#[derive(Debug, Clone)]
pub struct StressRecorder {
    /// The stress since the last sample (the engine's listener deposits
    /// into it).
    pub profile: StressProfile,
    /// Sample times, s, and `sigma_yy` profiles, Pa, of the stress picture.
    pub times: Vec<f64>,
    pub values: Vec<Vec<f64>>,
}

impl StressRecorder {
    /// Nothing recorded yet, accumulating into `profile`.
    pub fn new(profile: StressProfile) -> Self {
        Self {
            profile,
            times: Vec::new(),
            values: Vec::new(),
        }
    }
}

impl Recorder for StressRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        self.profile.sample(s.snap, s.setup.g.length());
        // The error column is the preparation's only: the momentum-based
        // estimate assumes a pile at rest.
        let rows: Vec<(SliceStress, f64, bool)> = match (s.prep, s.t == 0.0) {
            (Some(r), true) => r.profile.iter().map(|&(s, c)| (s, s.yy_noise, c)).collect(),
            _ => self
                .profile
                .stress(s.t)
                .into_iter()
                .map(|s| (s, f64::NAN, false))
                .collect(),
        };
        for (st, e, c) in &rows {
            tables
                .stress
                .row(prep::stress_row("fall", s.tm, st, *e, *c))?;
        }
        let sigma_yy: Vec<f64> = rows.iter().map(|r| r.0.yy).collect();
        self.times.push(s.t);
        self.values.push(sigma_yy.clone());
        self.profile.restart(s.t);
        m.sigma_yy = sigma_yy;
        Ok(())
    }

    fn finish(&self, end: &End<'_>, _result: &mut PipeFallResult) -> Result<(), CompareError> {
        // The picture's black: the largest weight above at t = 0 (the
        // bottom of the pile at rest), or without a preparation the largest
        // stress seen.
        let finite_max =
            |v: &mut dyn Iterator<Item = f64>| v.filter(|x| x.is_finite()).fold(0.0, f64::max);
        let stress_max = match end.prep {
            Some(r) => finite_max(&mut r.profile.iter().map(|(s, _)| s.weight)),
            None => finite_max(&mut self.values.iter().flatten().copied()),
        };
        let slices = &end.setup.slices;
        let space_time = SpaceTime {
            times: self.times.clone(),
            y0: slices.y0,
            dy: slices.dy,
            values: self.values.clone(),
        };
        figures::write_stress_spacetime(
            &space_time,
            stress_max,
            figures::tick(end.setup.t_end),
            &end.out.join("stress.png"),
        )?;
        if let Some(r) = end.prep {
            figures::write_hydrostatic(
                r,
                end.setup.pipe.width(),
                &end.out.join("hydrostatic.png"),
            )?;
        }
        Ok(())
    }
}
