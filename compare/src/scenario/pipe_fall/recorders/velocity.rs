//! The velocity profile across the pipe at every sample (`velocity.csv`)
//! and its mean over `t > 0`, whose largest jumps near each wall are the
//! shear lines the pile broke along (the summary's `shear_*`).

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::velocity::{shear_lines, velocity_profile};
use crate::output::num;
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::PipeFallResult;

#[derive(Debug, Clone)]
pub struct VelocityRecorder {
    /// Sums and sample counts of each column's mean `v_y` over `t > 0`.
    pub sum: Vec<f64>,
    pub samples: Vec<usize>,
}

impl VelocityRecorder {
    /// Nothing summed yet over `n_cols` columns.
    pub fn new(n_cols: usize) -> Self {
        Self {
            sum: vec![0.0; n_cols],
            samples: vec![0; n_cols],
        }
    }
}

impl Recorder for VelocityRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        _m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let prof = velocity_profile(s.snap, &s.setup.pipe, s.setup.n_cols);
        for (k, &(x, vy, n)) in prof.iter().enumerate() {
            tables
                .velocity
                .row([num(s.tm), num(x * 1e3), num(vy), n.to_string()])?;
            if s.t > 0.0 && vy.is_finite() {
                self.sum[k] += vy;
                self.samples[k] += 1;
            }
        }
        Ok(())
    }

    fn finish(&self, end: &End<'_>, result: &mut PipeFallResult) -> Result<(), CompareError> {
        let (pipe, n_cols) = (&end.setup.pipe, end.setup.n_cols);
        let mean_prof: Vec<(f64, f64, usize)> = (0..n_cols)
            .map(|k| {
                let x = pipe.x_left + (k as f64 + 0.5) * pipe.width() / n_cols as f64;
                let v = if self.samples[k] > 0 {
                    self.sum[k] / self.samples[k] as f64
                } else {
                    f64::NAN
                };
                (x, v, self.samples[k])
            })
            .collect();
        let (sl, sr) = shear_lines(&mean_prof, pipe);
        result.shear = [sl, sr];
        Ok(())
    }
}
