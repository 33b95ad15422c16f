//! The soft-sphere DEM reference of the suite, on rapier2d-f64
//! (docs/model.md sections 6 and 7).
//!
//! Two modes over one [`Engine`]:
//!
//! - [`DemMode::SpringDashpot`] (default), the granular reference: rapier's
//!   collision detection (BVH broad phase and parry2d narrow phase, run as a
//!   Verlet list with a skin; module `detect`) finds the contacts; our own
//!   law ([`law`]) gives the forces: a
//!   linear spring-dashpot normal force with `k_n`, `gamma_n` from `t_c` and
//!   `eps`, a Cundall-Strack tangential spring with dashpot and the Coulomb
//!   cap, history kept per contact while it lasts; a second-order velocity
//!   Verlet integrator moves the disks (module `soft`).
//! - [`DemMode::RapierNative`]: rapier's own impulse solver with restitution
//!   and friction coefficients on the same scene (module `native`), to
//!   measure how far a game-physics solver sits from the granular model.
//!
//! Rough walls: the scene's wall disks are immobile partners of infinite
//! mass and inertia with their wall's material in both modes, reported as
//! their wall (docs/dem.md, "Rough walls: wall disks").
//! [`Engine::checkpoint`] saves the spring-dashpot engine's whole state;
//! [`Engine::from_checkpoint`] resumes it bit for bit (module `checkpoint`).
//!
//! Both produce the scene crate's [`scene::Snapshot`] and, when a contact
//! ends, a [`scene::CollisionRecord`] (plus a fuller [`ContactSummary`]).
//! [`impact`] measures binary impacts (realised `eps`, `beta`, duration) in
//! either mode. The model, the integrator and the measured deviations are
//! described in docs/dem.md.
//! Everything is f64 and deterministic: the same scene and parameters give
//! the same bits.
//!
//! ```
//! use scene::{Disk, Material, Rect, Scene, Vec2, Wall};
//!
//! // A disk dropped on a floor at 0.5 m/s: the spring-dashpot contact of
//! // duration t_c gives back eps of the normal speed.
//! let mut s = Scene::new(Rect::new(Vec2::new(0.0, -0.01), Vec2::new(0.01, 0.01)));
//! s.gravity = Vec2::ZERO;
//! s.add_wall(Wall::floor("bottom", 0.0, Material::new(0.8, 0.0, -1.0)));
//! s.add_disk(Disk::with_density(Vec2::new(0.005, 0.6e-3), 0.5e-3, 2500.0).with_vel(Vec2::new(0.0, -0.5)));
//!
//! let params = dem::DemParams { t_c: 1e-6, ..Default::default() };
//! let mut engine = dem::Engine::new(&s, params)?;
//! engine.run_until(1e-3, &mut ())?;
//! let vy = engine.snapshot().vel[0].y;
//! // The linear law's restitution is eps exactly for an isolated contact,
//! // up to the time step's error: 50 steps per contact give -4.2e-4
//! // relative here (docs/dem.md), so 1e-3 holds with room.
//! assert!((vy / (0.8 * 0.5) - 1.0).abs() < 1e-3, "{vy}");
//! # Ok::<(), dem::DemError>(())
//! ```
#![warn(missing_docs)]

mod checkpoint;
mod detect;
mod error;
pub mod impact;
pub mod law;
mod native;
mod observer;
mod params;
mod soft;

pub use checkpoint::Checkpoint;
pub use error::DemError;
pub use observer::{ContactForce, ContactSummary, Observer, Stats};
pub use params::{DemMode, DemParams, TangentialMapping, TangentialRescale};

use checkpoint::{Reader, Writer};
use scene::{Material, Scene, Snapshot};

enum Inner {
    Soft(Box<soft::Soft>),
    Native(Box<native::Native>),
}

/// A DEM simulation of one scene.
pub struct Engine {
    inner: Inner,
    params: DemParams,
}

impl Engine {
    /// Validates `scene` and `params` and builds the engine at `t = 0`.
    pub fn new(scene: &Scene, params: DemParams) -> Result<Engine, DemError> {
        params.validate()?;
        scene.validate()?;
        let inner = match params.mode {
            DemMode::SpringDashpot => Inner::Soft(Box::new(soft::Soft::new(scene, &params)?)),
            DemMode::RapierNative => {
                // The same material rules as the spring-dashpot mode.
                law::ContactLaw::new(
                    &scene.material,
                    params.t_c,
                    false,
                    Default::default(),
                    Default::default(),
                    &|| "disk-disk material".into(),
                )?;
                for w in &scene.walls {
                    law::ContactLaw::new(
                        &w.material,
                        params.t_c,
                        false,
                        Default::default(),
                        Default::default(),
                        &|| format!("wall '{}'", w.name),
                    )?;
                }
                Inner::Native(Box::new(native::Native::new(scene, &params)?))
            }
        };
        Ok(Engine { inner, params })
    }

    /// The engine's complete state, from which [`Engine::from_checkpoint`]
    /// resumes a run bit-identical to the uninterrupted one (docs/dem.md,
    /// "Checkpoints"). Take it between steps. The rapier-native mode cannot
    /// be saved (rapier's solver keeps warm-start impulses and island state
    /// that it does not expose): [`DemError::NoCheckpoint`].
    pub fn checkpoint(&self) -> Result<Checkpoint, DemError> {
        match &self.inner {
            Inner::Soft(s) => {
                let mut w = Writer::new();
                put_params(&mut w, &self.params);
                s.save(&mut w);
                Ok(Checkpoint::from_encoded(w.finish(), s.time()))
            }
            Inner::Native(_) => Err(DemError::NoCheckpoint {
                mode: DemMode::RapierNative.name(),
            }),
        }
    }

    /// Resumes the run saved in `cp`: the same state, parameters, contact
    /// histories, counters and pending reports, and a fresh rapier
    /// detection world (which holds no state the forces depend on).
    pub fn from_checkpoint(cp: &Checkpoint) -> Result<Engine, DemError> {
        Engine::decode(cp.bytes())
    }

    /// Decodes checkpoint bytes into an engine.
    pub(crate) fn decode(bytes: &[u8]) -> Result<Engine, DemError> {
        let mut r = Reader::new(bytes)?;
        let params = get_params(&mut r)?;
        params.validate()?;
        if params.mode != DemMode::SpringDashpot {
            return Err(DemError::NoCheckpoint {
                mode: params.mode.name(),
            });
        }
        let soft = soft::Soft::load(&mut r, &params)?;
        r.end()?;
        Ok(Engine {
            inner: Inner::Soft(Box::new(soft)),
            params,
        })
    }

    /// The parameters the engine was built with.
    pub fn params(&self) -> &DemParams {
        &self.params
    }

    /// Advances one time step `dt`, reporting contacts that ended and disks
    /// that left. An error means the state became non-finite.
    pub fn step(&mut self, obs: &mut impl Observer) -> Result<(), DemError> {
        match &mut self.inner {
            Inner::Soft(s) => s.step(obs),
            Inner::Native(s) => s.step(obs),
        }
    }

    /// Steps until the time is within half a step of `t` (s); does nothing
    /// if `t` is not ahead.
    pub fn run_until(&mut self, t: f64, obs: &mut impl Observer) -> Result<(), DemError> {
        if !t.is_finite() {
            return Err(DemError::Param {
                key: "run_until time",
                value: t,
                expected: "a finite time, s",
            });
        }
        let dt = self.dt();
        while self.time() + 0.5 * dt <= t {
            self.step(obs)?;
        }
        Ok(())
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        match &self.inner {
            Inner::Soft(s) => s.time(),
            Inner::Native(s) => s.time(),
        }
    }

    /// The time step, s.
    pub fn dt(&self) -> f64 {
        match &self.inner {
            Inner::Soft(s) => s.dt(),
            Inner::Native(s) => s.dt(),
        }
    }

    /// The state of every disk still in the simulation (positions wrapped into
    /// the periodic cell).
    pub fn snapshot(&self) -> Snapshot {
        match &self.inner {
            Inner::Soft(s) => s.snapshot(),
            Inner::Native(s) => s.snapshot(),
        }
    }

    /// The current contacts with their forces, for observables and the
    /// contact virial. In the rapier-native mode: the contacts that received
    /// an impulse in the last step, force = impulse / dt.
    pub fn contacts(&self) -> impl Iterator<Item = ContactForce> + '_ {
        let (a, b) = match &self.inner {
            Inner::Soft(s) => (Some(s.contacts()), None),
            Inner::Native(s) => (None, Some(s.contacts().into_iter())),
        };
        a.into_iter().flatten().chain(b.into_iter().flatten())
    }

    /// Multiplies every live disk's velocity relative to the mass-weighted
    /// mean velocity `u` of the live disks, `v -> u + factor (v - u)`, and
    /// its spin, by `factor` (finite, `> 0`), between two steps (the
    /// preparation of a pile held at a granular temperature); the total
    /// momentum is unchanged. Returns `u`, m/s. Spring-dashpot mode only.
    pub fn scale_fluctuations(&mut self, factor: f64) -> Result<scene::Vec2, DemError> {
        if !(factor > 0.0 && factor.is_finite()) {
            return Err(DemError::ScaleFactor { factor });
        }
        match &mut self.inner {
            Inner::Soft(s) => Ok(s.scale_fluctuations(factor)),
            Inner::Native(_) => Err(DemError::NoRescale {
                mode: "rapier-native",
            }),
        }
    }

    /// Removes wall `wall` (e.g. the pipe's bottom). Its live contacts end at
    /// once and are reported at the next step.
    pub fn remove_wall(&mut self, wall: usize) -> Result<(), DemError> {
        match &mut self.inner {
            Inner::Soft(s) => s.remove_wall(wall),
            Inner::Native(s) => s.remove_wall(wall),
        }
    }

    /// Replaces the disk-disk material and every wall's material (one per
    /// wall of the scene, removed ones included, in scene order). Contact
    /// histories are kept.
    pub fn set_materials(&mut self, disk: Material, walls: &[Material]) -> Result<(), DemError> {
        match &mut self.inner {
            Inner::Soft(s) => s.set_materials(disk, walls),
            Inner::Native(s) => s.set_materials(disk, walls),
        }
    }

    /// The centres of the scene's wall disks (in scene order), m, as the
    /// engine holds them: fixed data in the spring-dashpot mode, the fixed
    /// rigid bodies' positions in the rapier-native mode. They never move.
    pub fn wall_disk_positions(&self) -> Vec<scene::Vec2> {
        match &self.inner {
            Inner::Soft(s) => s.wall_disk_positions(),
            Inner::Native(s) => s.wall_disk_positions(),
        }
    }

    /// Elastic energy held by the live contacts' springs, J (per unit
    /// length, as the masses): `sum_c m_ij (kn delta^2 + kt xi^2) / 2` over
    /// the normal and tangential springs (spring-dashpot mode only; the
    /// rapier-native mode has no springs). In a gas of soft disks a share of
    /// the energy always sits here: kinetic plus spring energy is what an
    /// elastic, smooth DEM gas conserves (docs/dem.md, "Elastic gases").
    pub fn spring_energy(&self) -> Option<f64> {
        match &self.inner {
            Inner::Soft(s) => Some(s.spring_energy()),
            Inner::Native(_) => None,
        }
    }

    /// Counters of the run.
    pub fn stats(&self) -> Stats {
        match &self.inner {
            Inner::Soft(s) => s.stats(),
            Inner::Native(s) => s.stats(),
        }
    }

    /// Normal stiffness `k_n = m_i (pi^2 + ln^2 eps_w) / t_c^2` of disk `i`
    /// against wall `wall`, N/m (spring-dashpot mode only).
    pub fn wall_stiffness(&self, i: usize, wall: usize) -> Option<f64> {
        match &self.inner {
            Inner::Soft(s) => s.wall_stiffness(i, wall),
            Inner::Native(_) => None,
        }
    }
}

fn put_params(w: &mut Writer, p: &DemParams) {
    w.f64(p.t_c);
    w.f64(p.dt_fraction);
    w.u8(match p.mode {
        DemMode::SpringDashpot => 0,
        DemMode::RapierNative => 1,
    });
    w.f64(p.skin_fraction);
    w.bool(p.clip_attractive);
    w.bool(p.edge_correction);
    w.u8(match p.tangential_rescale {
        TangentialRescale::SpringDashpot => 0,
        TangentialRescale::Spring => 1,
    });
    w.u8(match p.tangential_mapping {
        TangentialMapping::Release => 0,
        TangentialMapping::HalfPeriod => 1,
    });
    w.f64(p.native_frequency_dt);
    w.f64(p.native_damping_ratio);
}

fn get_params(r: &mut Reader) -> Result<DemParams, DemError> {
    let t_c = r.f64("t_c")?;
    let dt_fraction = r.f64("dt_fraction")?;
    let mode = match r.u8("the mode")? {
        0 => DemMode::SpringDashpot,
        1 => DemMode::RapierNative,
        b => {
            return Err(DemError::Checkpoint {
                problem: format!("the mode is {b}"),
                expected: "0 (spring-dashpot) or 1 (rapier-native)",
            })
        }
    };
    let skin_fraction = r.f64("skin_fraction")?;
    let clip_attractive = r.bool("clip_attractive")?;
    let edge_correction = r.bool("edge_correction")?;
    let tangential_rescale = match r.u8("tangential_rescale")? {
        0 => TangentialRescale::SpringDashpot,
        1 => TangentialRescale::Spring,
        b => {
            return Err(DemError::Checkpoint {
                problem: format!("tangential_rescale is {b}"),
                expected: "0 (spring-dashpot) or 1 (spring)",
            })
        }
    };
    let tangential_mapping = match r.u8("tangential_mapping")? {
        0 => TangentialMapping::Release,
        1 => TangentialMapping::HalfPeriod,
        b => {
            return Err(DemError::Checkpoint {
                problem: format!("tangential_mapping is {b}"),
                expected: "0 (release) or 1 (half-period)",
            })
        }
    };
    Ok(DemParams {
        t_c,
        dt_fraction,
        mode,
        skin_fraction,
        clip_attractive,
        edge_correction,
        tangential_rescale,
        tangential_mapping,
        native_frequency_dt: r.f64("native_frequency_dt")?,
        native_damping_ratio: r.f64("native_damping_ratio")?,
    })
}

#[cfg(test)]
mod tests {
    /// The engine can move to another thread (a comparison may run several
    /// scenes in parallel).
    #[test]
    fn engine_is_send() {
        fn send<T: Send>() {}
        send::<super::Engine>();
    }
}
