//! Rough walls: immobile disks that line a wall.
//!
//! The seed paper's flat walls order the first layer of disks; its open
//! problems ask for rough walls. A rough wall here is a row of fixed disks
//! ([`WallDisk`]) in front of a flat [`crate::Wall`]: each wall disk belongs
//! to one wall and takes that wall's material `(eps_w, mu_w, beta0_w)`
//! (docs/model.md section 3, with the wall disk as a partner of infinite mass
//! and inertia that never moves). The flat wall stays behind the row, so a
//! disk small enough to slip between two wall disks meets the flat wall.
//!
//! Wall disks may overlap each other and their own wall (a centre on the
//! wall line is the usual choice); a moving disk may not overlap a wall disk.

use crate::{Ball, Vec2};

/// One immobile disk of a rough wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallDisk {
    /// The shape; its radius is the wall disk's radius, m.
    pub ball: Ball,
    /// Position of the centre, m (it never changes).
    pub pos: Vec2,
    /// Index in [`crate::Scene::walls`] of the wall it lines: its material
    /// is that wall's, and engines report a collision with it as a
    /// collision with that wall.
    pub wall: usize,
}

impl WallDisk {
    /// A wall disk of radius `radius` at `pos`, lining wall `wall`.
    pub fn new(pos: Vec2, radius: f64, wall: usize) -> Self {
        Self {
            ball: Ball::new(radius),
            pos,
            wall,
        }
    }

    /// Radius, m.
    pub fn radius(&self) -> f64 {
        self.ball.radius
    }
}
