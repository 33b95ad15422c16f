//! Binary impacts in every engine: a disk against a flat wall or a second
//! disk, without gravity, measured by the event-driven engine, the DEM
//! (either mode) and Walton's closed form (docs/model.md section 3).
//!
//! Geometry: the unit normal at first touch is `n = (0, 1)` (from the
//! partner towards disk 1), the tangent `t = (-n_y, n_x) = (-1, 0)`. The
//! initial contact-point velocity is `v_c = (v_1 - v_2) - (a_1 w_1 + a_2
//! w_2) t` with `v_c.n = -v_n` and `v_c.t = v_t` (walls: `a_2 w_2 = 0`,
//! `v_2 = 0`); the pair's total momentum is zero. The disks start so that
//! they touch with that normal after `gap_steps` DEM time steps of free
//! flight (positions integrated backwards from the touching configuration),
//! so every engine sees the same first normal.
//!
//! Measured, in the frame of the normal at first touch (ED: the
//! collision's normal, which is that one up to round-off; DEM: its normal
//! at the onset; the DEM normal turns while the disks roll or slide past
//! each other, by about `v_t t_c / (a_1 + a_2)`, a finite-`t_c` effect):
//! `eps = -v_c'.n / v_c.n`, `beta = -v_c'.t / v_c.t` (NaN if `v_t = 0`), the
//! spins after, and the rebound angle of the contact-point velocity
//! `atan2(v_c'.t, v_c'.n)` (deg; Walton: `atan(-beta tan psi / eps)`).
//!
//! Walton's closed form: with `m_ij` the reduced mass (walls: `m_1`),
//! `beta` from `min(beta0, -1 + mu (1 + eps) (1 + 1/q) |v_n| / |v_t|)`, the
//! tangential impulse along `t` is `J_t = -(q / (1 + q)) m_ij (1 + beta)
//! v_t`, and since `n x t = 1`, `w_k' = w_k - J_t / (q m_k a_k)` for both
//! disks.

use super::comparison::Comparison;
use super::series::{Observable, Series, Source};
use crate::error::CompareError;
use scene::{Disk, Material, Rect, Scene, Vec2, Wall, WallRole, Q_DISK};

/// The impact's partner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Partner {
    /// A flat wall at `y = 0` (the material is the wall's).
    Wall,
    /// A second disk of this radius (m) and initial spin (rad/s).
    Disk {
        /// Radius, m.
        radius: f64,
        /// Initial spin, rad/s.
        spin: f64,
    },
}

/// One binary impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// The partner.
    pub partner: Partner,
    /// Radius of disk 1, m.
    pub radius: f64,
    /// Initial spin of disk 1, rad/s.
    pub spin: f64,
    /// Density of both disks, kg/m^3 (masses per unit length).
    pub density: f64,
    /// The contact's material.
    pub material: Material,
    /// Normal approach speed of the contact points `-v_c.n > 0`, m/s.
    pub v_n: f64,
    /// Tangential contact-point velocity `v_c.t`, m/s.
    pub v_t: f64,
}

/// What an impact gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rebound {
    /// Realised normal restitution.
    pub eps: f64,
    /// Realised tangential restitution (NaN if `v_t = 0`).
    pub beta: f64,
    /// Spin of disk 1 after, rad/s.
    pub spin1: f64,
    /// Spin of disk 2 after (NaN for a wall), rad/s.
    pub spin2: f64,
    /// Rebound angle of the contact-point velocity, deg.
    pub angle_deg: f64,
    /// Velocity of disk 1's centre after, m/s.
    pub vel1: Vec2,
    /// Contact duration, s (0 for ED and Walton).
    pub duration: f64,
    /// Largest overlap, m (0 for ED and Walton).
    pub max_overlap: f64,
}

impl Impact {
    /// The impact angle `psi` (deg): `tan psi = |v_t| / v_n`.
    pub fn psi_deg(&self) -> f64 {
        (self.v_t.abs() / self.v_n).atan().to_degrees()
    }

    fn masses(&self) -> (f64, f64) {
        let m = |a: f64| self.density * std::f64::consts::PI * a * a;
        match self.partner {
            Partner::Wall => (m(self.radius), f64::INFINITY),
            Partner::Disk { radius, .. } => (m(self.radius), m(radius)),
        }
    }

    /// Reduced mass `m_ij` (walls: `m_1`), kg/m.
    pub fn reduced_mass(&self) -> f64 {
        let (m1, m2) = self.masses();
        if m2.is_infinite() {
            m1
        } else {
            m1 * m2 / (m1 + m2)
        }
    }

    /// Checks the numbers, with a message naming the bad one.
    pub fn validate(&self) -> Result<(), CompareError> {
        let bad = |key: &str, value: f64, expected: &str| CompareError::BadValue {
            key: key.into(),
            value: ed::Short(value).to_string(),
            expected: expected.into(),
        };
        if !(self.v_n > 0.0 && self.v_n.is_finite()) {
            return Err(bad("v_n", self.v_n, "a finite normal speed > 0 m/s"));
        }
        if !self.v_t.is_finite() || !self.spin.is_finite() {
            return Err(bad("v_t", self.v_t, "finite tangential speeds and spins"));
        }
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(bad("radius", self.radius, "a finite radius > 0 m"));
        }
        if let Partner::Disk { radius, spin } = self.partner {
            if !(radius > 0.0 && radius.is_finite() && spin.is_finite()) {
                return Err(bad("radius2", radius, "a finite radius > 0 m"));
            }
        }
        Ok(())
    }

    /// The scene that makes the disks touch with normal `(0, 1)` after a
    /// free flight of `t_touch` seconds.
    pub fn scene(&self, t_touch: f64) -> Scene {
        let n = Vec2::Y;
        let t = Vec2::new(-n.y, n.x);
        let (m1, m2) = self.masses();
        let (a2, w2) = match self.partner {
            Partner::Wall => (0.0, 0.0),
            Partner::Disk { radius, spin } => (radius, spin),
        };
        // Relative velocity of the centres giving the contact velocity.
        let vc = -self.v_n * n + self.v_t * t;
        let vrel = vc + (self.radius * self.spin + a2 * w2) * t;
        let size = 10.0 * (self.radius + a2);
        let mut s = Scene::new(Rect::new(Vec2::splat(-size), Vec2::splat(size)));
        s.gravity = Vec2::ZERO;
        s.material = self.material;
        match self.partner {
            Partner::Wall => {
                s.add_wall(Wall::new(
                    "wall",
                    Vec2::ZERO,
                    n,
                    self.material,
                    WallRole::Other,
                ));
                s.add_disk(
                    Disk::new(self.radius * n - vrel * t_touch, self.radius, m1)
                        .with_vel(vrel)
                        .with_spin(self.spin),
                );
            }
            Partner::Disk { radius, spin } => {
                let (v1, v2) = (vrel * (m2 / (m1 + m2)), -vrel * (m1 / (m1 + m2)));
                s.add_disk(
                    Disk::new((self.radius + radius) * n - vrel * t_touch, self.radius, m1)
                        .with_vel(v1)
                        .with_spin(self.spin),
                );
                s.add_disk(
                    Disk::new(Vec2::ZERO, radius, m2)
                        .with_vel(v2)
                        .with_spin(spin),
                );
            }
        }
        s
    }

    /// Walton's closed form.
    pub fn walton(&self) -> Rebound {
        let m = &self.material;
        let (beta, _) = m.tangential_restitution(self.v_n, self.v_t.abs());
        let beta = if self.v_t == 0.0 { f64::NAN } else { beta };
        let b = if beta.is_nan() { m.beta0 } else { beta };
        let m_ij = self.reduced_mass();
        let jt = -(Q_DISK / (1.0 + Q_DISK)) * m_ij * (1.0 + b) * self.v_t;
        let (m1, m2) = self.masses();
        let spin1 = self.spin - jt / (Q_DISK * m1 * self.radius);
        let spin2 = match self.partner {
            Partner::Wall => f64::NAN,
            Partner::Disk { radius, spin } => spin - jt / (Q_DISK * m2 * radius),
        };
        let jn = m_ij * (1.0 + m.eps) * self.v_n;
        let (vn_after, vt_after) = (m.eps * self.v_n, -b * self.v_t);
        // Disk 1's centre velocity after: the scene's initial one plus the
        // impulse over m_1.
        let vel0 = self.scene(0.0).disks[0].vel;
        let t = Vec2::new(-1.0, 0.0);
        Rebound {
            eps: m.eps,
            beta,
            spin1,
            spin2,
            angle_deg: vt_after.atan2(vn_after).to_degrees(),
            vel1: vel0 + (jn * Vec2::Y + jt * t) / m1,
            duration: 0.0,
            max_overlap: 0.0,
        }
    }

    fn rebound(&self, vc_after: Vec2, n: Vec2, s: &scene::Snapshot) -> Rebound {
        let t = Vec2::new(-n.y, n.x);
        let (vn, vt) = (vc_after.dot(n), vc_after.dot(t));
        Rebound {
            eps: vn / self.v_n,
            beta: if self.v_t == 0.0 {
                f64::NAN
            } else {
                -vt / self.v_t
            },
            spin1: s.spin[0],
            spin2: s.spin.get(1).copied().unwrap_or(f64::NAN),
            angle_deg: vt.atan2(vn).to_degrees(),
            vel1: s.vel[0],
            duration: 0.0,
            max_overlap: 0.0,
        }
    }

    fn contact_velocity(&self, s: &scene::Snapshot, n: Vec2) -> Vec2 {
        let t = Vec2::new(-n.y, n.x);
        match self.partner {
            Partner::Wall => s.vel[0] - s.radius[0] * s.spin[0] * t,
            Partner::Disk { .. } => {
                s.vel[0] - s.vel[1] - (s.radius[0] * s.spin[0] + s.radius[1] * s.spin[1]) * t
            }
        }
    }

    /// The impact in a few words for messages: partner, speeds, radius.
    fn describe(&self) -> String {
        let partner = match self.partner {
            Partner::Wall => "a wall".to_string(),
            Partner::Disk { radius, .. } => format!("a disk of radius {} m", ed::Short(radius)),
        };
        format!(
            "the impact of a disk of radius {} m on {partner} at v_n = {} m/s, v_t = {} m/s",
            ed::Short(self.radius),
            ed::Short(self.v_n),
            ed::Short(self.v_t)
        )
    }

    /// The event-driven engine's rebound (touching after `t_touch` s).
    pub fn run_ed(&self, t_touch: f64) -> Result<Rebound, CompareError> {
        self.validate()?;
        let mut e = ed::Engine::new(&self.scene(t_touch), ed::EdParams::default())?;
        let mut rec = ed::Recorder::default();
        // One collision is all there is; a few events more would be a bug.
        for _ in 0..16 {
            if !rec.collisions.is_empty() {
                break;
            }
            if e.step(&mut rec)?.is_none() {
                break;
            }
        }
        let Some(c) = rec.collisions.first() else {
            return Err(CompareError::Inconsistent(format!(
                "the event-driven engine found no collision for {}; expected one within 16 events; lower v_n if it is extreme",
                self.describe()
            )));
        };
        let s = e.snapshot();
        let n = c.normal;
        Ok(self.rebound(self.contact_velocity(&s, n), n, &s))
    }

    /// The DEM's rebound (either mode; touching after `gap_steps` steps).
    pub fn run_dem(&self, params: dem::DemParams, gap_steps: f64) -> Result<Rebound, CompareError> {
        self.validate()?;
        #[derive(Default)]
        struct Catch(Option<dem::ContactSummary>);
        impl dem::Observer for Catch {
            fn on_contact(&mut self, s: &dem::ContactSummary) {
                self.0.get_or_insert(*s);
            }
        }
        let mut e = dem::Engine::new(&self.scene(gap_steps * params.dt()), params)?;
        let mut catch = Catch::default();
        // The contact lasts t_c = dt_fraction steps (the native mode one or
        // two); allow twenty contact durations.
        let max_steps = gap_steps as u64 + 2 + (20.0 * params.dt_fraction) as u64;
        while catch.0.is_none() && e.stats().steps < max_steps {
            e.step(&mut catch)?;
        }
        let Some(c) = catch.0 else {
            return Err(CompareError::Inconsistent(format!(
                "the DEM ({}) contact did not end within {max_steps} steps for {}; expected it to end within twenty contact durations; lower v_n if it is extreme",
                params.mode.name(),
                self.describe()
            )));
        };
        let s = e.snapshot();
        let n = Vec2::Y;
        let mut r = self.rebound(self.contact_velocity(&s, n), n, &s);
        r.duration = c.duration();
        r.max_overlap = c.max_overlap;
        Ok(r)
    }
}

/// The observables of an impact sweep, with their relative-error scales:
/// `beta` against 1 (its range is [-1, 1] and it crosses 0), spins against
/// `v_n / a_1` (the spin a contact speed `v_n` gives), angles against 1 deg,
/// and `vt1` against `v_n`.
pub fn impact_observables(pair: bool, spin_scale: f64, v_scale: f64) -> Vec<Observable> {
    let mut v = vec![
        Observable::new("eps", "", "effective normal restitution -v_n'/v_n"),
        Observable::new("beta", "", "effective tangential restitution -v_t'/v_t").with_scale(1.0),
        Observable::new("spin1", "rad/s", "spin of disk 1 after the impact").with_scale(spin_scale),
    ];
    if pair {
        v.push(
            Observable::new("spin2", "rad/s", "spin of disk 2 after the impact")
                .with_scale(spin_scale),
        );
    }
    v.push(
        Observable::new(
            "vt1",
            "m/s",
            "tangential velocity of disk 1's centre after the impact, along t = (-1, 0)",
        )
        .with_scale(v_scale),
    );
    v.push(
        Observable::new(
            "rebound_angle",
            "deg",
            "angle of the contact-point velocity after the impact to the normal",
        )
        .with_scale(1.0),
    );
    v
}

/// Adds one rebound at `x` to the observables of [`impact_observables`].
pub fn push_rebound(series: &mut Series, source: Source, x: f64, r: &Rebound) {
    let values = [
        ("eps", r.eps),
        ("beta", r.beta),
        ("spin1", r.spin1),
        ("spin2", r.spin2),
        ("rebound_angle", r.angle_deg),
        ("vt1", -r.vel1.x),
    ];
    for (name, y) in values {
        if let Some(o) = series.observable_mut(name) {
            o.push(source, x, y);
        }
    }
}

/// Runs `impact(x)` for each x in ED, DEM, optionally rapier-native and
/// Walton into a series of [`impact_observables`].
#[allow(clippy::too_many_arguments)]
pub fn impact_series(
    name: &str,
    about: &str,
    x_name: &str,
    x_unit: &str,
    xs: &[f64],
    impact: impl Fn(f64) -> Impact,
    dem_params: dem::DemParams,
    gap_steps: f64,
    native: bool,
) -> Result<Series, CompareError> {
    let first = impact(xs.first().copied().unwrap_or(0.0));
    let pair = matches!(first.partner, Partner::Disk { .. });
    let mut s = Series::new(name, about, x_name, x_unit);
    for o in impact_observables(pair, first.v_n / first.radius, first.v_n) {
        s.add(o);
    }
    let t_touch = gap_steps * dem_params.dt();
    for &x in xs {
        let imp = impact(x);
        push_rebound(&mut s, Source::Ed, x, &imp.run_ed(t_touch)?);
        push_rebound(&mut s, Source::Dem, x, &imp.run_dem(dem_params, gap_steps)?);
        if native {
            let p = dem::DemParams {
                mode: dem::DemMode::RapierNative,
                ..dem_params
            };
            push_rebound(&mut s, Source::RapierNative, x, &imp.run_dem(p, gap_steps)?);
        }
        push_rebound(&mut s, Source::Analytic, x, &imp.walton());
    }
    // Walton's closed form again at 400 points between the first and the
    // last x, for the plots: its kink at the stick/slip angle falls between
    // sample points and would otherwise be cut.
    if let (Some(&lo), Some(&hi)) = (xs.first(), xs.last()) {
        let mut fine = s.clone();
        for o in &mut fine.observables {
            o.curves.clear();
        }
        for k in 0..DENSE_POINTS {
            let f = k as f64 / (DENSE_POINTS - 1) as f64;
            let x = if k + 1 == DENSE_POINTS {
                hi
            } else {
                lo + (hi - lo) * f
            };
            push_rebound(&mut fine, Source::Analytic, x, &impact(x).walton());
        }
        s.dense = fine
            .observables
            .iter()
            .filter_map(|o| Some((o.name.clone(), o.curve(Source::Analytic)?.clone())))
            .collect();
    }
    Ok(s)
}

/// Points of the dense closed-form curves of an impact sweep's plots.
const DENSE_POINTS: usize = 400;

/// The metric pairs of an impact sweep: DEM and rapier-native against ED,
/// ED against Walton's closed form (DEM against Walton would repeat DEM
/// against ED, since ED applies Walton's rule).
pub fn standard_metrics(c: &mut Comparison) {
    c.compare(Source::Dem, Source::Ed)
        .compare(Source::RapierNative, Source::Ed)
        .compare(Source::Ed, Source::Analytic);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(v_t: f64) -> Impact {
        Impact {
            partner: Partner::Disk {
                radius: 1e-3,
                spin: 20.0,
            },
            radius: 0.5e-3,
            spin: -10.0,
            density: 2500.0,
            material: Material::new(0.9, 0.3, 0.4),
            v_n: 0.1,
            v_t,
        }
    }

    #[test]
    fn scene_has_the_requested_contact_velocity() {
        let imp = pair(0.05);
        let s = imp.scene(1e-4);
        let (d1, d2) = (s.disks[0], s.disks[1]);
        let n = Vec2::Y;
        let t = Vec2::new(-1.0, 0.0);
        let vc = d1.vel - d2.vel - (d1.radius() * d1.spin + d2.radius() * d2.spin) * t;
        assert!((vc.dot(n) + 0.1).abs() < 1e-15);
        assert!((vc.dot(t) - 0.05).abs() < 1e-15);
        // Zero total momentum.
        assert!((d1.mass * d1.vel + d2.mass * d2.vel).length() < 1e-18);
        // Touching after 1e-4 s with normal n.
        let sep = (d1.pos + d1.vel * 1e-4) - (d2.pos + d2.vel * 1e-4);
        assert!((sep - 1.5e-3 * n).length() < 1e-15);
    }

    #[test]
    fn the_plots_get_waltons_beta_densely_with_its_kink() {
        // Sample tangential speeds 0, 0.1, 0.2 m/s at v_n = 0.1: the stick
        // limit v_t = mu (1 + eps) (1 + 1/q) v_n / (1 + beta0) = 0.1179 m/s
        // falls between the last two samples.
        let m = Material::new(0.9, 0.3, 0.4);
        let kink = m.stick_tan_psi() * 0.1;
        let xs = [0.0, 0.1, 0.2];
        let s = impact_series(
            "s",
            "",
            "v_t",
            "m/s",
            &xs,
            pair,
            dem::DemParams::default(),
            2.0,
            false,
        )
        .unwrap();
        let beta = s.dense_for("beta").expect("a dense beta curve");
        assert_eq!(beta.len(), DENSE_POINTS);
        assert_eq!((beta.x[0], beta.x[DENSE_POINTS - 1]), (0.0, 0.2));
        // Sticking (beta0) up to the kink, sliding (below beta0) beyond it:
        // points on both sides between the samples 0.1 and 0.2.
        let near = |lo: f64, hi: f64| {
            beta.x
                .iter()
                .zip(&beta.y)
                .filter(|(x, _)| **x > lo && **x < hi)
                .map(|(_, y)| *y)
                .collect::<Vec<_>>()
        };
        assert!(near(0.1, kink).iter().all(|&b| b == 0.4));
        assert!(near(kink + 1e-3, 0.2).iter().all(|&b| b < 0.4));
        assert!(!near(0.1, kink).is_empty() && !near(kink + 1e-3, 0.2).is_empty());
        // The samples themselves (CSV, metrics) are untouched.
        assert_eq!(
            s.observable("beta")
                .unwrap()
                .curve(Source::Analytic)
                .unwrap()
                .len(),
            3
        );
    }

    #[test]
    fn ed_applies_waltons_rule() {
        for v_t in [0.0, 0.02, 0.3] {
            let imp = pair(v_t);
            let w = imp.walton();
            let e = imp.run_ed(1e-4).unwrap();
            // ED applies the same rule: agreement to round-off (1e-12 of
            // spins of order 100 rad/s; ratios of speeds of 0.1 m/s).
            assert!((e.eps - w.eps).abs() < 1e-12, "{e:?} {w:?}");
            assert!((e.spin1 - w.spin1).abs() < 1e-9, "{e:?} {w:?}");
            assert!((e.spin2 - w.spin2).abs() < 1e-9, "{e:?} {w:?}");
            assert!((e.vel1 - w.vel1).length() < 1e-13, "{e:?} {w:?}");
            if v_t != 0.0 {
                assert!((e.beta - w.beta).abs() < 1e-12, "{e:?} {w:?}");
            }
        }
    }
}
