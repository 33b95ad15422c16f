//! Binary-impact measurements (docs/model.md section 8, after Chung & Ooi 2011):
//! one disk against a flat wall, or two disks against each other, without
//! gravity, at a given normal and tangential contact-point speed. The run
//! goes until the contact has ended and reports the realised normal and
//! tangential restitution, the contact duration and the rebound spin.
//!
//! Conventions of docs/model.md section 3: `n` points from the partner to the
//! disk, `t = (-n_y, n_x)`, the contact-point velocity is
//! `v_c = (v_i - v_j) - (a_i w_i + a_j w_j) t`; realised
//! `eps = -v_c'.n / v_c.n` and `beta = -v_c'.t / v_c.t`.

use crate::{ContactSummary, DemError, DemParams, Engine, Observer};
use scene::{Disk, Material, Rect, Scene, Vec2, Wall, WallRole};

/// What the disk hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// A flat wall (a floor at `y = 0`) with the setup's material.
    Wall,
    /// A second disk of radius `radius2`, moving opposite.
    Disk,
}

/// A binary impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactSetup {
    /// What the disk hits.
    pub target: Target,
    /// Radius of the disk, m.
    pub radius: f64,
    /// Radius of the second disk (disk target only), m.
    pub radius2: f64,
    /// Density, kg/m^3 (masses per unit length, as the scene crate does).
    pub density: f64,
    /// The contact's material (the wall's, or the disk-disk one).
    pub material: Material,
    /// Normal approach speed of the contact points, `-v_c.n > 0`, m/s.
    pub v_n: f64,
    /// Tangential contact-point velocity `v_c.t`, m/s.
    pub v_t: f64,
    /// Initial gap in units of `v_n dt`: selects where in a time step the
    /// contact begins. Default 3.25.
    pub gap_steps: f64,
}

impl ImpactSetup {
    /// A 1 mm glass disk (radius 0.5 mm) hitting `target` head-on at 0.1 m/s.
    pub fn new(target: Target, material: Material) -> Self {
        Self {
            target,
            radius: 0.5e-3,
            radius2: 0.5e-3,
            density: scene::GLASS_DENSITY,
            material,
            v_n: 0.1,
            v_t: 0.0,
            gap_steps: 3.25,
        }
    }

    /// The same setup with tangential contact-point velocity `v_t` (m/s).
    pub fn with_tangential(mut self, v_t: f64) -> Self {
        self.v_t = v_t;
        self
    }

    /// The impact angle's tangent `tan psi = |v_t| / |v_n|`.
    pub fn tan_psi(&self) -> f64 {
        self.v_t.abs() / self.v_n
    }

    /// The scene: disk 0 above its partner, moving at the setup's contact
    /// velocity; no gravity.
    pub fn scene(&self, dt: f64) -> Scene {
        let gap = self.gap_steps * self.v_n * dt;
        let mut s = Scene::new(Rect::new(Vec2::new(-0.01, -0.01), Vec2::new(0.01, 0.01)));
        s.gravity = Vec2::ZERO;
        s.material = self.material;
        // t = (-1, 0) for n = (0, 1): a contact velocity v_t along t is an
        // x velocity -v_t.
        match self.target {
            Target::Wall => {
                s.add_wall(Wall::new(
                    "wall",
                    Vec2::ZERO,
                    Vec2::Y,
                    self.material,
                    WallRole::Other,
                ));
                let d = Disk::with_density(
                    Vec2::new(0.0, self.radius + gap),
                    self.radius,
                    self.density,
                )
                .with_vel(Vec2::new(-self.v_t, -self.v_n));
                s.add_disk(d);
            }
            Target::Disk => {
                let d1 = Disk::with_density(
                    Vec2::new(0.0, self.radius + self.radius2 + gap),
                    self.radius,
                    self.density,
                );
                let d2 = Disk::with_density(Vec2::ZERO, self.radius2, self.density);
                // Share the relative velocity so the total momentum is zero.
                let (m1, m2) = (d1.mass, d2.mass);
                let v = Vec2::new(-self.v_t, -self.v_n);
                s.add_disk(d1.with_vel(v * (m2 / (m1 + m2))));
                s.add_disk(d2.with_vel(-v * (m1 / (m1 + m2))));
            }
        }
        s
    }
}

/// What a binary impact realised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactOutcome {
    /// Realised normal restitution `-v_n' / v_n`.
    pub eps: f64,
    /// Realised tangential restitution `-v_t' / v_t` (NaN if `v_t = 0`).
    pub beta: f64,
    /// Normal and tangential contact-point velocity after the impact, m/s.
    pub v_after: Vec2,
    /// Spin of disk 0 after the impact, rad/s.
    pub spin_after: f64,
    /// The contact's summary (duration, impulse, energy lost).
    pub contact: ContactSummary,
    /// Time steps taken.
    pub steps: u64,
}

/// Walton's prediction of the tangential restitution (docs/model.md section 3):
/// `min(beta0, -1 + mu (1 + eps) (1 + 1/q) / tan psi)`.
pub fn walton_beta(m: &Material, tan_psi: f64) -> f64 {
    m.tangential_restitution(1.0, tan_psi).0
}

#[derive(Default)]
struct Catch {
    first: Option<ContactSummary>,
    count: usize,
}

impl Observer for Catch {
    fn on_contact(&mut self, s: &ContactSummary) {
        self.count += 1;
        self.first.get_or_insert(*s);
    }
}

/// Contact-point velocity of disk 0 relative to its partner, in the
/// `(n, t)` frame with `n = (0, 1)`.
fn contact_velocity(engine: &Engine, target: Target) -> Vec2 {
    let s = engine.snapshot();
    let n = Vec2::Y;
    let t = Vec2::new(-n.y, n.x);
    let vc = match target {
        Target::Wall => s.vel[0] - s.radius[0] * s.spin[0] * t,
        Target::Disk => {
            s.vel[0] - s.vel[1] - (s.radius[0] * s.spin[0] + s.radius[1] * s.spin[1]) * t
        }
    };
    Vec2::new(vc.dot(n), vc.dot(t))
}

/// Runs the impact and measures it. Errors: bad setup values, bad
/// parameters, or no contact that ended within `20 t_c` after the expected
/// onset (a disk that came to rest on the wall, say).
pub fn measure(setup: &ImpactSetup, params: DemParams) -> Result<ImpactOutcome, DemError> {
    let bad = |key, value, expected| DemError::Param {
        key,
        value,
        expected,
    };
    if !(setup.v_n > 0.0 && setup.v_n.is_finite()) {
        return Err(bad(
            "impact v_n",
            setup.v_n,
            "a finite approach speed v_n > 0 m/s",
        ));
    }
    if !setup.v_t.is_finite() {
        return Err(bad(
            "impact v_t",
            setup.v_t,
            "a finite tangential speed, m/s",
        ));
    }
    if !(setup.gap_steps >= 0.0 && setup.gap_steps.is_finite()) {
        return Err(bad(
            "impact gap_steps",
            setup.gap_steps,
            "a finite gap_steps >= 0",
        ));
    }
    let scene = setup.scene(params.dt());
    let mut engine = Engine::new(&scene, params)?;
    let before = contact_velocity(&engine, setup.target);
    let mut catch = Catch::default();
    let max_steps = (setup.gap_steps + 2.0) as u64 + (20.0 * params.dt_fraction) as u64;
    while catch.first.is_none() && engine.stats().steps < max_steps {
        engine.step(&mut catch)?;
    }
    let Some(contact) = catch.first else {
        return Err(bad(
            "impact steps",
            max_steps as f64,
            "a contact that ends within 20 t_c (the disk did not rebound)",
        ));
    };
    // Velocities are constant once the contact has ended (no gravity).
    let after = contact_velocity(&engine, setup.target);
    Ok(ImpactOutcome {
        eps: -after.x / before.x,
        beta: if before.y == 0.0 {
            f64::NAN
        } else {
            -after.y / before.y
        },
        v_after: after,
        spin_after: engine.snapshot().spin[0],
        contact,
        steps: engine.stats().steps,
    })
}
