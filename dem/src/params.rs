//! The DEM engine's configuration: contact duration, time-step fraction,
//! mode and the few numerical knobs, each validated with its allowed range.
//!
//! The contact duration `t_c` fixes every stiffness and damping through the
//! formulas of docs/model.md section 6; `dt = t_c / dt_fraction` follows. With
//! `k_n` proportional to the pair's reduced mass `m_ij`, `t_c` (and so the
//! step) is the same for every pair, the smallest reduced mass included.

use crate::DemError;
use serde::{Deserialize, Serialize};

/// Which contact model drives the disks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum DemMode {
    /// The granular soft-sphere model (docs/model.md section 6): rapier's
    /// collision detection finds the contacts, our linear spring-dashpot and
    /// Cundall-Strack laws give the forces, a velocity-Verlet integrator moves
    /// the disks. The default.
    #[default]
    SpringDashpot,
    /// rapier2d's own impulse solver (docs/model.md section 7): restitution and
    /// friction coefficients, its contact softness made stiff. Measures how far
    /// a game-physics solver sits from the granular collision model.
    RapierNative,
}

impl DemMode {
    /// The mode's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            DemMode::SpringDashpot => "spring-dashpot",
            DemMode::RapierNative => "rapier-native",
        }
    }
}

/// How the Cundall-Strack spring is rescaled when the Coulomb cap acts
/// (docs/model.md section 6; docs/dem.md, "Tangential rescale").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TangentialRescale {
    /// Spring plus dashpot sit at the limit: `-k_t xi - gamma_t v_t = F_t`
    /// (Luding 2008). The default: the realised `beta` converges in `dt` and
    /// stays near Walton's law.
    #[default]
    SpringDashpot,
    /// The spring alone sits at the limit: `k_t |xi| = mu F_n`. When the
    /// dashpot alone pushes the trial force over the cap (early in an
    /// impact, where `F_n` is small) this charges the spring with energy it
    /// never had; measured `beta` then exceeds 1 in the micro-slip range.
    Spring,
}

/// How the Cundall-Strack spring `k_t` and dashpot `gamma_t` are chosen
/// from `beta0` (docs/dem.md, "Tangential mapping"). Both make the free
/// (uncapped) tangential oscillation of the contact point, effective mass
/// `m_t = m_ij q / (1 + q)`, rebound with `v_t' = -beta0 v_t` after a time
/// `T`: for `beta0 > 0` half a damped period, `k_t = m_t (pi^2 + ln^2
/// beta0) / T^2`, `gamma_t = -2 m_t ln(beta0) / T`; for `beta0 <= 0` an
/// undamped spring with `w_t T = arccos(-beta0)`. They differ in `T`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TangentialMapping {
    /// `T = t_*`, the release time of the normal force: the instant at which
    /// `F_n = k_n delta + gamma_n d(delta)/dt` returns to zero,
    /// `w t_* = pi - atan2(2 eta w, w^2 - eta^2)` with `w = pi / t_c`,
    /// `eta = -ln(eps) / t_c` (`t_* = t_c` at `eps = 1`, `0.9959 t_c` at
    /// 0.98, `0.9787 t_c` at 0.9, `0.8618 t_c` at 0.5). The Coulomb cap
    /// `mu max(F_n, 0)` is zero from `t_*` on, with or without
    /// `clip_attractive`, so this is when the tangential force really ends:
    /// a sticking impact then rebounds with exactly `beta0` in the limit
    /// `tan psi / mu -> 0`, at every `eps`. The default.
    #[default]
    Release,
    /// `T = t_c` (the half-period setting of MercuryDPM-style codes, this
    /// crate's mapping before the release time was taken into account): the
    /// oscillation is cut at `t_*` before it completes, and a sticking impact
    /// rebounds with `beta0 + 0.0028` at `eps = 0.98`, `+ 0.014` at 0.9,
    /// `+ 0.050` at 0.5 (`beta0 = 0.5`, `tan psi -> 0`).
    HalfPeriod,
}

/// DEM parameters. Every field has a default; parameter files may give any
/// subset (unknown keys are rejected).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemParams {
    /// Contact duration `t_c` of a binary collision, s (docs/model.md section 6).
    /// Default `1e-5` s: for the pipe experiment's 1 mm glass disks at
    /// `~0.03 m/s` this is an overlap of `~1e-7 m` (1e-4 of a diameter).
    pub t_c: f64,
    /// Steps per contact duration: `dt = t_c / dt_fraction`. At least 10.
    /// Default 50.
    pub dt_fraction: f64,
    /// The contact model. Default [`DemMode::SpringDashpot`].
    pub mode: DemMode,
    /// Verlet skin of the contact list, in units of the smallest disk radius:
    /// rapier's collision detection runs with this prediction distance and is
    /// repeated only once some disk has moved half of it since the last run,
    /// which keeps the contact set exact (docs/dem.md, "Contact detection").
    /// 0 runs the detection every step. In `[0, 1]`. Default 0.2.
    pub skin_fraction: f64,
    /// Cut the attractive part of the normal force (`F_n = max(0, ...)`).
    /// Default `false`: the force is `k_n delta + gamma_n d(delta)/dt` for
    /// the whole overlap, so the realised restitution and contact duration are
    /// exactly the `eps` and `t_c` the coefficients were built from. With
    /// `true` the contact releases when the force reaches zero, slightly
    /// before the overlap does, and the realised `eps` is larger
    /// (docs/dem.md, "The normal force sign").
    pub clip_attractive: bool,
    /// Correct the impulse of the step in which a contact starts or ends for
    /// the jump of the dashpot force at the contact's edge, which otherwise
    /// makes impacts first-order in `dt` (docs/dem.md, "Integrator").
    /// Default `true`.
    pub edge_correction: bool,
    /// How the tangential spring is rescaled on sliding. Default
    /// [`TangentialRescale::SpringDashpot`].
    pub tangential_rescale: TangentialRescale,
    /// Which time the tangential spring and dashpot are tuned to (the
    /// rebound `beta0` after the release time `t_*` or after `t_c`).
    /// Dimensionless choice. Default [`TangentialMapping::Release`].
    pub tangential_mapping: TangentialMapping,
    /// Rapier-native mode only: the contact constraint's natural frequency
    /// times `dt` (rapier's `contact_softness.natural_frequency * dt`).
    /// Larger is stiffer. In `(0, 10]`. Default 1.
    pub native_frequency_dt: f64,
    /// Rapier-native mode only: the contact constraint's damping ratio
    /// (rapier's `contact_softness.damping_ratio`). In `(0, 100]`. Default 1.
    pub native_damping_ratio: f64,
}

impl Default for DemParams {
    fn default() -> Self {
        Self {
            t_c: 1e-5,
            dt_fraction: 50.0,
            mode: DemMode::SpringDashpot,
            skin_fraction: 0.2,
            clip_attractive: false,
            edge_correction: true,
            tangential_rescale: TangentialRescale::SpringDashpot,
            tangential_mapping: TangentialMapping::Release,
            native_frequency_dt: 1.0,
            native_damping_ratio: 1.0,
        }
    }
}

fn check(key: &'static str, value: f64, ok: bool, expected: &'static str) -> Result<(), DemError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(DemError::Param {
            key,
            value,
            expected,
        })
    }
}

impl DemParams {
    /// The time step `t_c / dt_fraction`, s.
    pub fn dt(&self) -> f64 {
        self.t_c / self.dt_fraction
    }

    /// Checks every field against its range.
    pub fn validate(&self) -> Result<(), DemError> {
        check(
            "t_c",
            self.t_c,
            self.t_c > 0.0,
            "a finite contact duration t_c > 0 s",
        )?;
        check(
            "dt_fraction",
            self.dt_fraction,
            self.dt_fraction >= 10.0,
            "dt_fraction >= 10 (dt = t_c / dt_fraction must be well below t_c for the explicit integrator)",
        )?;
        check(
            "skin_fraction",
            self.skin_fraction,
            (0.0..=1.0).contains(&self.skin_fraction),
            "0 <= skin_fraction <= 1 (in units of the smallest disk radius)",
        )?;
        check(
            "native_frequency_dt",
            self.native_frequency_dt,
            self.native_frequency_dt > 0.0 && self.native_frequency_dt <= 10.0,
            "0 < native_frequency_dt <= 10",
        )?;
        check(
            "native_damping_ratio",
            self.native_damping_ratio,
            self.native_damping_ratio > 0.0 && self.native_damping_ratio <= 100.0,
            "0 < native_damping_ratio <= 100",
        )?;
        Ok(())
    }
}
