//! The records of a short-fall run: one snapshot's observables
//! ([`Sample`]), one engine's samples ([`EngineRun`]), one realization's
//! ([`Realization`]) and the ensemble's ([`ShortFallRun`]).

use super::ShortFallParams;
use crate::observables::profile::Slices;
use serde::{Deserialize, Serialize};

/// The observables of one snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Centre of mass height, m.
    pub y_cm: f64,
    /// Centre of mass vertical velocity, m/s.
    pub vy_cm: f64,
    /// Translational kinetic energy, J/m.
    pub e_tr: f64,
    /// Rotational kinetic energy, J/m.
    pub e_rot: f64,
    /// Potential energy from the removed bottom, J/m.
    pub e_pot: f64,
    /// Energy dissipated by collisions so far, J/m.
    pub e_diss: f64,
    /// Mean vertical velocity of the wall-layer disks' contact points, m/s
    /// (NaN if the layer is empty).
    pub slip: f64,
    /// Disks in the wall layer (a mean over runs need not be whole).
    pub n_wall: f64,
    /// Mean vertical velocity of the wall layer (one `d0`), m/s.
    pub vy_wall: f64,
    /// Mean vertical velocity of the centre layer (one `d0`), m/s.
    pub vy_centre: f64,
    /// Packing fraction of the core.
    pub phi_core: f64,
    /// Packing fraction of each slice.
    pub profile: Vec<f64>,
    /// Collisions per particle so far, `2 C / N` (DEM: contacts begun;
    /// wall collisions count once).
    pub collisions: f64,
}

/// One engine's samples.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EngineRun {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
    /// Events (ED: collisions, crossings; DEM: steps).
    pub events: u64,
    /// Disks that left through the outflow.
    pub exits: u64,
    /// Wall time, s.
    pub wall_s: f64,
}

impl EngineRun {
    /// The values of one observable over the samples.
    pub fn values(&self, f: impl Fn(&Sample) -> f64) -> Vec<f64> {
        self.samples.iter().map(f).collect()
    }

    /// Sample times, ms.
    pub fn t_ms(&self) -> Vec<f64> {
        self.values(|s| s.t * 1e3)
    }

    /// The ensemble mean of runs sampled at the same times: every field
    /// averaged sample by sample (the slip over the runs whose wall layer
    /// is not empty), events and exits summed.
    pub fn mean(runs: &[&EngineRun]) -> EngineRun {
        let Some(first) = runs.first() else {
            return EngineRun::default();
        };
        let n = runs.len() as f64;
        let samples = (0..first.samples.len())
            .map(|k| {
                let at: Vec<&Sample> = runs.iter().map(|r| &r.samples[k]).collect();
                let avg = |f: &dyn Fn(&Sample) -> f64| at.iter().map(|s| f(s)).sum::<f64>() / n;
                let slips: Vec<f64> = at
                    .iter()
                    .map(|s| s.slip)
                    .filter(|x| x.is_finite())
                    .collect();
                let slip = if slips.is_empty() {
                    f64::NAN
                } else {
                    slips.iter().sum::<f64>() / slips.len() as f64
                };
                Sample {
                    t: at[0].t,
                    y_cm: avg(&|s| s.y_cm),
                    vy_cm: avg(&|s| s.vy_cm),
                    e_tr: avg(&|s| s.e_tr),
                    e_rot: avg(&|s| s.e_rot),
                    e_pot: avg(&|s| s.e_pot),
                    e_diss: avg(&|s| s.e_diss),
                    slip,
                    n_wall: avg(&|s| s.n_wall),
                    vy_wall: avg(&|s| s.vy_wall),
                    vy_centre: avg(&|s| s.vy_centre),
                    phi_core: avg(&|s| s.phi_core),
                    profile: (0..at[0].profile.len())
                        .map(|j| at.iter().map(|s| s.profile[j]).sum::<f64>() / n)
                        .collect(),
                    collisions: avg(&|s| s.collisions),
                }
            })
            .collect();
        EngineRun {
            samples,
            events: runs.iter().map(|r| r.events).sum(),
            exits: runs.iter().map(|r| r.exits).sum(),
            wall_s: runs.iter().map(|r| r.wall_s).sum(),
        }
    }
}

/// One realization of the protocol: one seed, both engines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Realization {
    /// The packing's seed.
    pub seed: u64,
    /// The event-driven run.
    pub ed: EngineRun,
    /// The DEM run.
    pub dem: EngineRun,
    /// Total mass, kg/m.
    pub mass: f64,
    /// Packing fraction of the initial bulk band, if the pile has one.
    pub phi_bulk: Option<f64>,
    /// Largest `|E_kin + E_pot + E_diss - E(0)|` of the ED run over the
    /// samples, relative to the kinetic plus dissipated energy (NaN once a
    /// disk has left).
    pub ed_balance_rel: f64,
    /// Largest relative overlap the ED engine's check found at a sample.
    pub ed_max_overlap_rel: f64,
}

/// The result of a short-fall run: the ensemble means over the
/// realizations and the realizations themselves.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortFallRun {
    /// The parameters.
    pub params: ShortFallParams,
    /// The slices of the packing profiles.
    pub slices: Slices,
    /// Mean total mass, kg/m.
    pub mass: f64,
    /// Vertical gravity, m/s^2 (negative).
    pub g_y: f64,
    /// The event-driven runs' ensemble mean.
    pub ed: EngineRun,
    /// The DEM runs' ensemble mean.
    pub dem: EngineRun,
    /// Every realization, in seed order.
    pub realizations: Vec<Realization>,
}
