//! Engine-independent observables of a falling pipe packing.
//!
//! Everything here takes [`scene::Snapshot`]s (the state of the disks at one
//! time) and [`scene::CollisionRecord`]s (one per collision), which both the
//! event-driven engine and the soft-sphere reference produce, so the same
//! code measures either. The definitions follow docs/model.md section 5 (the
//! seed paper's pipe experiment) and are stated in full in
//! `docs/pipe-fall.md`:
//!
//! - [`activity`]: collisions per particle in a trailing time window;
//! - [`profile`]: packing fraction in horizontal slices (exact disk-strip
//!   areas);
//! - [`velocity`]: vertical velocity across the pipe width, wall and centre
//!   layers, centre of mass against free fall;
//! - [`cracks`]: empty regions spanning the pipe from wall to wall, and their
//!   tracking in time;
//! - [`spin`]: spin correlation of neighbours;
//! - [`energy`]: translational, rotational, potential and dissipated energy;
//! - [`arch`]: dilution bands, the dynamic arch and the activity front
//!   (the monodisperse contrast);
//! - [`stress`]: the kinetic plus collisional stress tensor in slices, and
//!   the weight above each slice it balances in a pile at rest.

pub mod activity;
pub mod arch;
pub mod cracks;
pub mod energy;
pub mod profile;
pub mod spin;
pub mod stress;
pub mod velocity;

use scene::{Scene, Vec2, WallRole};

/// The pipe's cross-section: the x positions of its two side walls, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pipe {
    /// x of the left wall's line, m.
    pub x_left: f64,
    /// x of the right wall's line, m.
    pub x_right: f64,
}

impl Pipe {
    /// A pipe between two wall positions (in either order), m.
    pub fn new(x_a: f64, x_b: f64) -> Self {
        Self {
            x_left: x_a.min(x_b),
            x_right: x_a.max(x_b),
        }
    }

    /// The pipe of a scene: its two vertical side walls (role
    /// [`WallRole::Side`], normals `+x` and `-x`). `None` if the scene does
    /// not have exactly one of each.
    pub fn from_scene(scene: &Scene) -> Option<Self> {
        let mut left = None;
        let mut right = None;
        for w in scene.walls.iter().filter(|w| w.role == WallRole::Side) {
            let n = w.normal();
            if (n - Vec2::X).length() < 1e-12 {
                if left.is_some() {
                    return None;
                }
                left = Some(w.point().x);
            } else if (n - Vec2::NEG_X).length() < 1e-12 {
                if right.is_some() {
                    return None;
                }
                right = Some(w.point().x);
            }
        }
        match (left, right) {
            (Some(l), Some(r)) if r > l => Some(Self::new(l, r)),
            _ => None,
        }
    }

    /// Width `L`, m.
    pub fn width(&self) -> f64 {
        self.x_right - self.x_left
    }

    /// x of the pipe axis, m.
    pub fn centre(&self) -> f64 {
        0.5 * (self.x_left + self.x_right)
    }

    /// Distance of `x` from the nearer wall line, m.
    pub fn wall_distance(&self, x: f64) -> f64 {
        (x - self.x_left).min(self.x_right - x)
    }
}
