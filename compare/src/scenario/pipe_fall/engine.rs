//! The engine a pipe-fall run drives (`engine = ed | dem`): the
//! event-driven hard-disk engine or the soft-sphere reference, behind the
//! few calls the protocol needs (`docs/pipe-fall.md`, "The pipe in the
//! DEM"). Both start from the same scene and report the same snapshots and
//! collision records, so every observable is measured by the same code.
//!
//! The stress: the event-driven engine's collision records carry the
//! disk's position, and the observer deposits their impulses; the DEM's
//! records do not (a contact spans many steps), so every
//! [`DEM_STRESS_EVERY`] steps the driver hands each current contact's
//! force times that interval to the observer as an impulse
//! ([`PileObserver::contact_impulse`]): the time integral of the contact
//! virial, sampled.

use crate::error::CompareError;
use scene::{Material, Scene, Snapshot, Vec2};

/// DEM steps between two depositions of the contact forces into the
/// stress, each as force times this many steps. A contact lasts
/// `dt_fraction` steps (50 by default), so its force history is sampled at
/// five points or more.
pub const DEM_STRESS_EVERY: u64 = 10;

/// What a pipe-fall observer receives from either engine.
pub trait PileObserver: ed::Observer + dem::Observer {
    /// An impulse `dp` (kg m/s) received by a disk whose centre is at
    /// height `y_i` through a contact of branch vector `r` (from the
    /// partner's centre, or a wall's contact point, to the disk's centre).
    fn contact_impulse(&mut self, y_i: f64, r: Vec2, dp: Vec2);
}

/// Which engine runs the pile.
#[allow(clippy::large_enum_variant)]
pub enum PileEngine {
    /// The event-driven engine.
    Ed(ed::Engine),
    /// The soft-sphere reference (spring-dashpot mode).
    Dem(Box<dem::Engine>),
}

impl PileEngine {
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        match self {
            Self::Ed(e) => e.time(),
            Self::Dem(e) => e.time(),
        }
    }

    /// Events (ED) or time steps (DEM) so far.
    pub fn events(&self) -> u64 {
        match self {
            Self::Ed(e) => e.stats().events,
            Self::Dem(e) => e.stats().steps,
        }
    }

    /// Runs to time `t` s (the DEM to the last step at or before it, within
    /// half a step), reporting to `obs`; `ed_error` wraps an event-driven
    /// engine's error (a collapse suggests the TC model).
    pub fn run_until(
        &mut self,
        t: f64,
        obs: &mut impl PileObserver,
        ed_error: &dyn Fn(ed::EdError) -> CompareError,
    ) -> Result<(), CompareError> {
        match self {
            Self::Ed(e) => e.run_until(t, obs).map_err(ed_error),
            Self::Dem(e) => {
                let dt = e.dt();
                let every = DEM_STRESS_EVERY as f64 * dt;
                while e.time() + 0.5 * dt <= t {
                    e.step(obs)?;
                    if e.stats().steps.is_multiple_of(DEM_STRESS_EVERY) {
                        for c in e.contacts() {
                            obs.contact_impulse(c.pos.y, c.branch, c.force * every);
                        }
                    }
                }
                Ok(())
            }
        }
    }

    /// The disks' state now.
    pub fn snapshot(&self) -> Snapshot {
        match self {
            Self::Ed(e) => e.snapshot(),
            Self::Dem(e) => e.snapshot(),
        }
    }

    /// Overlaps deeper than round-off, as (depth over contact distance,
    /// description): the event-driven engine's check; none for the DEM,
    /// whose overlaps are its contacts.
    pub fn overlaps(&self) -> Vec<(f64, String)> {
        match self {
            Self::Ed(e) => e
                .check()
                .into_iter()
                .map(|o| {
                    (
                        o.relative(),
                        format!("disk {} and {:?} by {:e} m", o.i, o.partner, o.depth),
                    )
                })
                .collect(),
            Self::Dem(_) => Vec::new(),
        }
    }

    /// Scales the velocities about their mean by `factor` (the
    /// preparation's thermostat).
    pub fn scale_fluctuations(&mut self, factor: f64) -> Result<(), CompareError> {
        match self {
            Self::Ed(e) => e.scale_fluctuations(factor).map(|_| ())?,
            Self::Dem(e) => e.scale_fluctuations(factor).map(|_| ())?,
        }
        Ok(())
    }

    /// Removes wall `w`.
    pub fn remove_wall(&mut self, w: usize) -> Result<(), CompareError> {
        match self {
            Self::Ed(e) => e.remove_wall(w)?,
            Self::Dem(e) => e.remove_wall(w)?,
        }
        Ok(())
    }

    /// Switches the materials.
    pub fn set_materials(
        &mut self,
        disk: Material,
        walls: &[Material],
    ) -> Result<(), CompareError> {
        match self {
            Self::Ed(e) => e.set_materials(disk, walls)?,
            Self::Dem(e) => e.set_materials(disk, walls)?,
        }
        Ok(())
    }

    /// The engine's exact state as bytes.
    pub fn checkpoint_bytes(&self) -> Result<Vec<u8>, CompareError> {
        Ok(match self {
            Self::Ed(e) => e.checkpoint().to_bytes(),
            Self::Dem(e) => e.checkpoint()?.to_bytes(),
        })
    }

    /// An engine of the kind `dem` says from [`PileEngine::checkpoint_bytes`];
    /// the error message says what is wrong.
    pub fn from_checkpoint(dem: bool, bytes: &[u8]) -> Result<Self, String> {
        if dem {
            let cp = dem::Checkpoint::from_bytes(bytes)
                .map_err(|e| format!("its DEM state does not decode ({e})"))?;
            let e = dem::Engine::from_checkpoint(&cp)
                .map_err(|e| format!("its DEM state is refused ({e})"))?;
            Ok(Self::Dem(Box::new(e)))
        } else {
            let cp = ed::Checkpoint::from_bytes(bytes)
                .map_err(|e| format!("its engine state does not decode ({e})"))?;
            let e = ed::Engine::from_checkpoint(&cp)
                .map_err(|e| format!("its engine state is refused ({e})"))?;
            Ok(Self::Ed(e))
        }
    }

    /// The engine for `scene`: event-driven with `ed` parameters, or the
    /// DEM with `dem` parameters.
    pub fn new(
        scene: &Scene,
        ed: Option<ed::EdParams>,
        dem: dem::DemParams,
    ) -> Result<Self, CompareError> {
        Ok(match ed {
            Some(p) => Self::Ed(ed::Engine::new(scene, p)?),
            None => Self::Dem(Box::new(dem::Engine::new(scene, dem)?)),
        })
    }
}
