//! The contact force law of the soft-sphere reference (docs/model.md section 6).
//!
//! Normal: a linear spring-dashpot on the overlap `delta`,
//! `F_n = k_n delta + gamma_n d(delta)/dt` with
//! `k_n = m_ij (pi^2 + ln^2 eps) / t_c^2` and `gamma_n = -2 m_ij ln(eps) / t_c`,
//! so that a binary collision lasts exactly `t_c` and leaves with
//! `v_n' = -eps v_n`.
//!
//! Tangential: a Cundall-Strack spring on the elongation `xi` (integrated from
//! the tangential contact velocity while the contact lasts) with a dashpot,
//! `F_t = -k_t xi - gamma_t v_t`, capped by Coulomb at `mu max(F_n, 0)`; at the
//! cap the spring is rescaled so that the force sits at the limit: by default
//! spring plus dashpot, `-k_t xi - gamma_t v_t = F_t` (Luding, Granular
//! Matter 10, 235 (2008); the spring alone, `k_t |xi| = mu F_n`, lets the
//! dashpot charge the spring and is kept as an option, see
//! [`TangentialRescale`]). With the contact
//! point's effective mass `m_t = m_ij q / (1 + q)` the free (uncapped)
//! tangential oscillation rebounds with `v_t' = -beta0 v_t` after a time `T`:
//!
//! - `beta0 > 0`: `k_t = m_t (pi^2 + ln^2 beta0) / T^2`,
//!   `gamma_t = -2 m_t ln(beta0) / T` (half a damped period in `T`);
//! - `beta0 <= 0`: an undamped spring with `w_t T = arccos(-beta0)`,
//!   `k_t = m_t (arccos(-beta0) / T)^2` (`beta0 = -1`: `k_t = 0`).
//!
//! `T` is set by [`TangentialMapping`]: by default the release time `t_*` at
//! which the normal force returns to zero ([`release_time`]; from then on
//! the cap `mu max(F_n, 0)` is zero, so the tangential force ends there
//! whether or not the attractive end is clipped), so that a sticking impact
//! rebounds with `beta0` in the limit `tan psi / mu -> 0` at every `eps`;
//! or `t_c` (the half-period mapping). Derivation and measurements:
//! docs/dem.md, "Tangential mapping".
//!
//! Every coefficient is proportional to the pair's reduced mass (walls:
//! `m_ij = m_i`), so a [`ContactLaw`] stores them per unit reduced mass and
//! `t_c` is the same for every pair.

use crate::{DemError, TangentialMapping, TangentialRescale};
use scene::{Material, Q_DISK};
use std::f64::consts::PI;

/// The release time `t_*` of a binary collision with the linear normal law of
/// restitution `eps` and duration `t_c`, s: the first instant after the
/// onset at which `F_n = k_n delta + gamma_n d(delta)/dt` is zero again.
/// With `delta = (v / w) e^(-eta t) sin(w t)`, `w = pi / t_c`,
/// `eta = -ln(eps) / t_c`, `F_n / m_ij = v e^(-eta t) [((w^2 - eta^2) / w)
/// sin(w t) + 2 eta cos(w t)]`, zero at `tan(w t_*) = -2 eta w / (w^2 -
/// eta^2)` with `w t_*` in `(pi / 2, pi]`: `w t_* = pi - atan2(2 eta w, w^2 -
/// eta^2)` (docs/dem.md, "The normal force sign"). `t_* = t_c` at `eps = 1`.
pub fn release_time(eps: f64, t_c: f64) -> f64 {
    let (w, eta) = normal_oscillator(eps, t_c);
    (PI - (2.0 * eta * w).atan2(w * w - eta * eta)) / w
}

/// The normal oscillator of a binary collision with restitution `eps` and
/// duration `t_c` (docs/model.md section 6): its angular frequency
/// `w = pi / t_c`, 1/s, and decay rate `eta = gamma_n / (2 m_ij) =
/// -ln(eps) / t_c`, 1/s (the overlap goes as `e^(-eta t) sin(w t)`).
pub fn normal_oscillator(eps: f64, t_c: f64) -> (f64, f64) {
    (PI / t_c, -eps.ln() / t_c)
}

/// The normal stiffness `k_n = m_ij (pi^2 + ln^2 eps) / t_c^2` of a pair
/// of reduced mass `m_ij` (walls: `m_ij = m_i`), N/m (docs/model.md
/// section 6).
pub fn normal_stiffness(m_ij: f64, eps: f64, t_c: f64) -> f64 {
    let le = eps.ln();
    m_ij * (PI * PI + le * le) / (t_c * t_c)
}

/// The coefficients of one material, per unit reduced mass `m_ij`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// `k_n / m_ij`, 1/s^2.
    pub kn: f64,
    /// `gamma_n / m_ij`, 1/s.
    pub gn: f64,
    /// `k_t / m_ij`, 1/s^2.
    pub kt: f64,
    /// `gamma_t / m_ij`, 1/s.
    pub gt: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Cut the attractive normal force (`F_n >= 0`).
    pub clip: bool,
    /// How the tangential spring is rescaled on sliding.
    pub rescale: TangentialRescale,
}

/// The force of one contact at one instant, in the contact frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawForce {
    /// Normal force on disk `i` (along `n`, positive repulsive), N.
    pub f_n: f64,
    /// Tangential force on disk `i` (along `t`), N.
    pub f_t: f64,
    /// The updated tangential spring elongation, m.
    pub xi: f64,
    /// The force's edge value (overlap and elongation zero, same velocities):
    /// the part that jumps when the contact starts or ends. Normal, N.
    pub edge_n: f64,
    /// Tangential edge value, N.
    pub edge_t: f64,
    /// True if the Coulomb cap acted.
    pub sliding: bool,
    /// Stick margin `mu max(F_n, 0) - |F_t trial|`, N: positive while the
    /// contact sticks. Its sign change locates a stick-slip transition
    /// inside a step.
    pub margin: f64,
}

impl ContactLaw {
    /// The law of `material` for contact duration `t_c`, the tangential
    /// spring tuned by `mapping`. `owner` names the material in errors.
    /// `eps = 0` (infinite damping) is refused.
    pub fn new(
        material: &Material,
        t_c: f64,
        clip: bool,
        rescale: TangentialRescale,
        mapping: TangentialMapping,
        owner: &dyn Fn() -> String,
    ) -> Result<Self, DemError> {
        let Material { eps, mu, beta0 } = *material;
        let bad = |param, value, expected| DemError::Material {
            owner: owner(),
            param,
            value,
            expected,
        };
        if !(eps > 0.0 && eps <= 1.0) {
            return Err(bad(
                "eps",
                eps,
                "0 < eps <= 1 (eps = 0 needs an infinite dashpot)",
            ));
        }
        material
            .check()
            .map_err(|f| bad(f.param, f.value, f.expected))?;
        let kn = normal_stiffness(1.0, eps, t_c);
        let (_, eta) = normal_oscillator(eps, t_c);
        let gn = 2.0 * eta;
        // Contact-point effective mass per unit reduced mass: q / (1 + q).
        let mt = Q_DISK / (1.0 + Q_DISK);
        // The time the free tangential oscillation rebounds in.
        let t = match mapping {
            TangentialMapping::Release => release_time(eps, t_c),
            TangentialMapping::HalfPeriod => t_c,
        };
        let (kt, gt) = if mu == 0.0 {
            (0.0, 0.0)
        } else if beta0 > 0.0 {
            let lb = beta0.ln();
            (mt * (PI * PI + lb * lb) / (t * t), -2.0 * mt * lb / t)
        } else {
            let w = (-beta0).acos() / t;
            (mt * w * w, 0.0)
        };
        Ok(Self {
            kn,
            gn,
            kt,
            gt,
            mu,
            clip,
            rescale,
        })
    }

    /// Normal stiffness of a pair of reduced mass `m_ij`, N/m.
    pub fn k_n(&self, m_ij: f64) -> f64 {
        self.kn * m_ij
    }

    /// Evaluates the law for a pair of reduced mass `m_ij` at overlap
    /// `delta > 0`, normal and tangential contact velocities `vn`, `vt`
    /// (`vn < 0` approaching) and spring elongation `xi` (already advanced to
    /// this instant).
    #[inline]
    pub fn force(&self, m_ij: f64, delta: f64, vn: f64, vt: f64, xi: f64) -> LawForce {
        let mut f_n = m_ij * (self.kn * delta - self.gn * vn);
        let mut edge_n = -m_ij * self.gn * vn;
        if self.clip {
            f_n = f_n.max(0.0);
            edge_n = edge_n.max(0.0);
        }
        let cap = self.mu * f_n.max(0.0);
        let trial = -m_ij * (self.kt * xi + self.gt * vt);
        let (f_t, xi, sliding) = if trial.abs() > cap {
            let f_t = cap.copysign(trial);
            let xi = if self.kt == 0.0 {
                xi
            } else {
                match self.rescale {
                    // Spring plus dashpot at the limit: -k_t xi - gamma_t v_t = F_t.
                    TangentialRescale::SpringDashpot => -(f_t / m_ij + self.gt * vt) / self.kt,
                    // The spring alone at the limit: -k_t xi = F_t.
                    TangentialRescale::Spring => -f_t / (m_ij * self.kt),
                }
            };
            (f_t, xi, true)
        } else {
            (trial, xi, false)
        };
        let edge_cap = self.mu * edge_n.max(0.0);
        let edge_trial = -m_ij * self.gt * vt;
        let edge_t = edge_trial.clamp(-edge_cap, edge_cap);
        LawForce {
            f_n,
            f_t,
            xi,
            edge_n,
            edge_t,
            sliding,
            margin: cap - trial.abs(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law_with(m: Material, mapping: TangentialMapping) -> ContactLaw {
        ContactLaw::new(&m, 1e-5, false, TangentialRescale::Spring, mapping, &|| {
            "test".into()
        })
        .unwrap()
    }

    fn law(m: Material) -> ContactLaw {
        law_with(m, TangentialMapping::Release)
    }

    /// The normal oscillator `m delta'' = -k delta - gamma delta'` has
    /// frequency `w = sqrt(k/m - eta^2) = pi / t_c` and decay
    /// `exp(-eta t_c) = eps` (docs/model.md section 6).
    #[test]
    fn normal_coefficients_give_t_c_and_eps() {
        for eps in [0.5, 0.9, 0.98, 1.0] {
            let l = law(Material::new(eps, 0.5, 0.5));
            let eta = l.gn / 2.0;
            let w = (l.kn - eta * eta).sqrt();
            // Pure algebra in f64: agreement to round-off (1e-12 relative).
            assert!(
                (w * 1e-5 - PI).abs() < 1e-12,
                "eps {eps}: w t_c = {}",
                w * 1e-5
            );
            assert!(((-eta * 1e-5).exp() - eps).abs() < 1e-12);
        }
    }

    /// The tangential oscillator with `m_t = m_ij / 3` rebounds with
    /// `beta0` after the mapping's time `T` (the release time `t_*` or
    /// `t_c`): `beta = -exp(-eta_t T) [cos(w_t T) - (eta_t / w_t) sin(w_t
    /// T)]`.
    #[test]
    fn tangential_coefficients_give_beta0() {
        let t_c = 1e-5;
        for eps in [0.5, 0.9, 1.0] {
            for (mapping, t) in [
                (TangentialMapping::Release, release_time(eps, t_c)),
                (TangentialMapping::HalfPeriod, t_c),
            ] {
                for beta0 in [-0.9, -0.5, 0.0, 0.3, 0.5, 0.9, 1.0] {
                    let l = law_with(Material::new(eps, 0.5, beta0), mapping);
                    let mt = Q_DISK / (1.0 + Q_DISK);
                    let eta = l.gt / (2.0 * mt);
                    let w = (l.kt / mt - eta * eta).sqrt();
                    let beta = -(-eta * t).exp() * ((w * t).cos() - eta / w * (w * t).sin());
                    // Round-off only (1e-12).
                    assert!(
                        (beta - beta0).abs() < 1e-12,
                        "{mapping:?} eps {eps} beta0 {beta0}: got {beta}"
                    );
                }
            }
        }
        let smooth = law(Material::new(0.9, 0.5, -1.0));
        assert_eq!((smooth.kt, smooth.gt), (0.0, 0.0));
    }

    /// The normal force of the free binary collision vanishes at the release
    /// time, is positive before it, and the release is `t_c` without damping.
    #[test]
    fn release_time_is_where_the_normal_force_vanishes() {
        let t_c = 1e-5;
        assert_eq!(release_time(1.0, t_c), t_c);
        for eps in [0.1, 0.5, 0.9, 0.98] {
            let l = law(Material::new(eps, 0.5, 0.5));
            let (w, eta) = (PI / t_c, l.gn / 2.0);
            // F_n / m_ij of delta = (1 / w) e^(-eta t) sin(w t), v = 1 m/s.
            let f = |t: f64| {
                let (s, c) = (w * t).sin_cos();
                let delta = (-eta * t).exp() * s / w;
                let rate = (-eta * t).exp() * (c - eta / w * s);
                l.kn * delta + l.gn * rate
            };
            let ts = release_time(eps, t_c);
            // Relative to the peak force, about w: round-off (1e-9 of it).
            assert!(f(ts).abs() < 1e-9 * w, "eps {eps}: F_n(t_*) = {}", f(ts));
            assert!(ts > 0.5 * t_c && ts < t_c, "eps {eps}: t_* = {ts:e}");
            for k in 0..100 {
                assert!(f(ts * k as f64 / 100.0) > 0.0, "eps {eps}: k {k}");
            }
        }
    }

    #[test]
    fn coulomb_cap_rescales_the_spring() {
        let l = law(Material::new(0.9, 0.5, 0.5));
        let (m, delta) = (1e-3, 1e-7);
        // A large elongation: the trial force exceeds mu F_n.
        let f = l.force(m, delta, 0.0, 0.0, 1e-3);
        assert!(f.sliding);
        assert!((f.f_t.abs() - 0.5 * f.f_n).abs() <= 1e-12 * f.f_n);
        // The spring alone sits at the limit.
        assert!((m * l.kt * f.xi.abs() - 0.5 * f.f_n).abs() <= 1e-12 * f.f_n);
        assert!(f.f_t < 0.0 && f.xi > 0.0);
        // Spring plus dashpot at the limit: re-evaluating with the rescaled
        // spring gives exactly the capped force.
        let l2 = ContactLaw {
            rescale: TangentialRescale::SpringDashpot,
            ..l
        };
        let vt = 0.3;
        let f2 = l2.force(m, delta, 0.0, vt, 1e-3);
        let again = -m * (l2.kt * f2.xi + l2.gt * vt);
        assert!(
            (again - f2.f_t).abs() <= 1e-9 * f2.f_n,
            "{again} vs {}",
            f2.f_t
        );
    }

    #[test]
    fn attractive_normal_force_only_without_clipping() {
        let mut l = law(Material::new(0.5, 0.0, -1.0));
        // Separating fast at small overlap: the dashpot wins.
        let f = l.force(1.0, 1e-9, 1.0, 0.0, 0.0);
        assert!(f.f_n < 0.0);
        l.clip = true;
        assert_eq!(l.force(1.0, 1e-9, 1.0, 0.0, 0.0).f_n, 0.0);
    }

    #[test]
    fn zero_restitution_is_refused() {
        let e = ContactLaw::new(
            &Material::new(0.0, 0.5, 0.5),
            1e-5,
            false,
            TangentialRescale::SpringDashpot,
            TangentialMapping::Release,
            &|| "disk-disk material".into(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "disk-disk material: eps = 0 cannot be used by the spring-dashpot contact law, expected 0 < eps <= 1 (eps = 0 needs an infinite dashpot)"
        );
    }
}
