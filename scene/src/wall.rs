//! A flat wall: a parry2d half-space at a pose, with its own material.

use crate::{HalfSpace, Material, Pose, Vec2};

/// What a wall is for; lets a protocol find "the bottom" to remove it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallRole {
    /// A vertical side wall of a pipe.
    Side,
    /// The bottom of a pipe, removed when the fall starts.
    Bottom,
    /// Any other wall.
    Other,
}

/// A flat wall: the line through `pose.translation` whose normal points into
/// the domain. The solid is the parry2d [`HalfSpace`] behind it (parry's
/// half-space normal points out of the solid, so it is the same vector).
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name used in messages and outputs ("left", "bottom", ...).
    pub name: String,
    /// The solid half-space, in the wall's local frame.
    pub shape: HalfSpace,
    /// Where the half-space sits; its translation is a point on the wall line.
    pub pose: Pose,
    /// The wall's own `(eps_w, mu_w, beta0_w)`.
    pub material: Material,
    /// What the wall is for.
    pub role: WallRole,
}

impl Wall {
    /// A wall through `point` whose unit normal `normal` points into the
    /// domain (it is normalised here).
    pub fn new(
        name: impl Into<String>,
        point: Vec2,
        normal: Vec2,
        material: Material,
        role: WallRole,
    ) -> Self {
        Self {
            name: name.into(),
            shape: HalfSpace::new(normal.normalize_or_zero()),
            pose: Pose::from_translation(point),
            material,
            role,
        }
    }

    /// A vertical wall at `x`; `facing_right` means the domain lies at larger x.
    pub fn vertical(
        name: impl Into<String>,
        x: f64,
        facing_right: bool,
        material: Material,
    ) -> Self {
        let n = if facing_right { Vec2::X } else { Vec2::NEG_X };
        Self::new(name, Vec2::new(x, 0.0), n, material, WallRole::Side)
    }

    /// A horizontal floor at height `y`, the domain above it.
    pub fn floor(name: impl Into<String>, y: f64, material: Material) -> Self {
        Self::new(name, Vec2::new(0.0, y), Vec2::Y, material, WallRole::Bottom)
    }

    /// Unit normal pointing into the domain, in world coordinates.
    pub fn normal(&self) -> Vec2 {
        self.pose.rotation * self.shape.normal
    }

    /// A point on the wall line, world coordinates.
    pub fn point(&self) -> Vec2 {
        self.pose.translation
    }

    /// Signed distance of `p` from the wall line, positive on the domain side, m.
    pub fn distance(&self, p: Vec2) -> f64 {
        self.normal().dot(p - self.point())
    }
}
