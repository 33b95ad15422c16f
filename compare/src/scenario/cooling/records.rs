//! The records of a cooling run: one engine's samples ([`EngineRun`]), one
//! realization's ([`Realization`]) and the ensemble's ([`CoolingRun`]), with
//! the pressures computed from the samples' virials.

use super::theory::Gas;
use super::CoolingParams;
use serde::{Deserialize, Serialize};

/// One engine's samples.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EngineRun {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Translational temperature `E_tr / N` at each sample, J/m.
    pub t_tr: Vec<f64>,
    /// Rotational temperature `2 E_rot / N` at each sample, J/m.
    pub t_rot: Vec<f64>,
    /// Collisions per particle `2 C / N` at each sample.
    pub tau: Vec<f64>,
    /// Energy dissipated by collisions up to each sample, J/m.
    pub e_diss: Vec<f64>,
    /// Centre of each pressure interval, s.
    pub t_mid: Vec<f64>,
    /// Mean translational temperature of each interval (the mean of its end
    /// values), J/m.
    pub t_tr_interval: Vec<f64>,
    /// Pressure over each interval, Pa (N/m^2 for cylinders of unit length).
    pub pressure: Vec<f64>,
    /// `P / (n <T_tr>)` over each interval.
    pub z: Vec<f64>,
    /// Time-averaged `Z` over the run: `sum P dt / (n sum <T_tr> dt)`.
    pub z_mean: f64,
    /// Wall time, s.
    pub wall_s: f64,
}

impl EngineRun {
    /// The ensemble mean of runs sampled at the same times: temperatures,
    /// collisions, dissipation, interval temperatures and pressures averaged
    /// point by point; `Z` recomputed from the mean pressure and
    /// temperature; wall times summed. `n_density`: `N / V`, 1/m^2.
    pub fn mean(runs: &[&EngineRun], n_density: f64) -> EngineRun {
        let Some(first) = runs.first() else {
            return EngineRun::default();
        };
        let n = runs.len() as f64;
        let avg = |f: &dyn Fn(&EngineRun) -> &Vec<f64>| -> Vec<f64> {
            (0..f(first).len())
                .map(|k| runs.iter().map(|r| f(r)[k]).sum::<f64>() / n)
                .collect()
        };
        let mut m = EngineRun {
            t: first.t.clone(),
            t_tr: avg(&|r| &r.t_tr),
            t_rot: avg(&|r| &r.t_rot),
            tau: avg(&|r| &r.tau),
            e_diss: avg(&|r| &r.e_diss),
            t_mid: first.t_mid.clone(),
            t_tr_interval: avg(&|r| &r.t_tr_interval),
            pressure: avg(&|r| &r.pressure),
            z: Vec::new(),
            z_mean: f64::NAN,
            wall_s: runs.iter().map(|r| r.wall_s).sum(),
        };
        m.set_z(n_density);
        m
    }

    /// Fills `z` and `z_mean` from the pressures and interval
    /// temperatures.
    pub(super) fn set_z(&mut self, n_density: f64) {
        self.z = self
            .pressure
            .iter()
            .zip(&self.t_tr_interval)
            .map(|(p, t)| p / (n_density * t))
            .collect();
        let (mut p_sum, mut t_sum) = (0.0, 0.0);
        for k in 1..self.t.len() {
            let dt = self.t[k] - self.t[k - 1];
            p_sum += self.pressure[k - 1] * dt;
            t_sum += n_density * self.t_tr_interval[k - 1] * dt;
        }
        self.z_mean = if t_sum > 0.0 { p_sum / t_sum } else { f64::NAN };
    }
}

/// One realization: one seed's initial state in both engines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Realization {
    /// The seed of the initial state.
    pub seed: u64,
    /// The event-driven run.
    pub ed: EngineRun,
    /// The DEM run.
    pub dem: EngineRun,
    /// Events of the event-driven cooling run (collisions, crossings).
    pub ed_events: u64,
    /// Steps of the DEM run.
    pub dem_steps: u64,
    /// Largest relative overlap the event-driven engine's check found at a
    /// sample (round-off only).
    pub ed_max_overlap_rel: f64,
}

/// The result of a cooling run: ensemble means and the realizations.
#[derive(Debug, Clone, PartialEq)]
pub struct CoolingRun {
    /// The parameters.
    pub params: CoolingParams,
    /// The theory's gas (density, material).
    pub gas: Gas,
    /// Initial temperatures `(T_tr, T_rot)`, J/m (the same in every
    /// realization: each is rescaled to them exactly).
    pub start: (f64, f64),
    /// Enskog collision frequency at the start, 1/s.
    pub f0: f64,
    /// The event-driven runs' ensemble mean.
    pub ed: EngineRun,
    /// The DEM runs' ensemble mean.
    pub dem: EngineRun,
    /// Every realization, in seed order.
    pub realizations: Vec<Realization>,
}

/// Fills the pressure columns of `r` from the interval virials `w` (the
/// virial integrated over each interval, J/m) and the box.
pub(super) fn pressures(r: &mut EngineRun, w: &[f64], n_density: f64, area: f64) {
    for k in 1..r.t.len() {
        let dt = r.t[k] - r.t[k - 1];
        let t_mean = 0.5 * (r.t_tr[k] + r.t_tr[k - 1]);
        r.t_mid.push(0.5 * (r.t[k] + r.t[k - 1]));
        r.t_tr_interval.push(t_mean);
        r.pressure
            .push(n_density * t_mean + w[k - 1] / (2.0 * area * dt));
    }
    r.set_z(n_density);
}
