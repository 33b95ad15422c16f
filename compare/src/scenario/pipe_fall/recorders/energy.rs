//! Energies and activity at every sample (`energy.csv`): the kinetic,
//! potential and dissipated energies, the balance `E_kin + E_pot + E_diss -
//! E(0)` while no disk has left (NaN after, module docs of
//! [`super::super`]), the collisions so far and in the activity window;
//! for the summary, the balance's largest error and `E_kin(0)`.

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::energy::Energies;
use crate::output::num;
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::PipeFallResult;

#[derive(Debug, Clone, Default)]
pub struct EnergyRecorder {
    /// `(E(0), E_kin(0))`, J/m.
    pub e0: Option<(f64, f64)>,
    /// Largest `|balance| / |E(0)|` (NaN once a disk has left) and
    /// `|balance|`, J/m.
    pub max_rel: f64,
    pub max_abs: f64,
}

impl Recorder for EnergyRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let (snap, ev) = (s.snap, s.events);
        let e = Energies::of(snap, s.setup.g);
        let total = e.mechanical() + ev.dissipated;
        let (e_start, _) = *self.e0.get_or_insert((e.mechanical(), e.kinetic()));
        let (bal, bal_rel) = if ev.exits == 0 {
            let b = total - e_start;
            (b, b / e_start.abs())
        } else {
            (f64::NAN, f64::NAN)
        };
        if bal_rel.is_nan() {
            self.max_rel = f64::NAN;
        } else if !self.max_rel.is_nan() {
            self.max_rel = self.max_rel.max(bal_rel.abs());
            self.max_abs = self.max_abs.max(bal.abs());
        }
        let present: Vec<u32> = snap.id.iter().map(|&i| s.activity[i]).collect();
        // NaN once no disk is left (a mean over none; an empty float sum
        // is -0.0, which would print as a negative activity).
        let mean_act = if present.is_empty() {
            f64::NAN
        } else {
            present.iter().map(|&a| a as f64).sum::<f64>() / present.len() as f64
        };
        let max_act = present.iter().copied().max().unwrap_or(0);
        m.activity_mean = mean_act;
        tables.energy.row([
            num(s.tm),
            num(e.translational),
            num(e.rotational),
            num(e.potential),
            num(ev.dissipated),
            num(total),
            num(bal),
            num(bal_rel),
            snap.len().to_string(),
            ev.activity.total().to_string(),
            s.window_events.to_string(),
            num(mean_act),
            max_act.to_string(),
        ])
    }

    fn finish(&self, _end: &End<'_>, result: &mut PipeFallResult) -> Result<(), CompareError> {
        let (_, e_kin0) = self.e0.expect("the schedule has at least t = 0");
        result.max_balance_rel = self.max_rel;
        result.max_balance_abs = self.max_abs;
        result.e_kin0 = e_kin0;
        Ok(())
    }
}
