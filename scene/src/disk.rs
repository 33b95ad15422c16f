//! A disk: a parry2d ball with its state of motion.

use crate::{Ball, Vec2};

/// Moment-of-inertia factor of a solid disk (cylinder): `I = q m a^2`, `q = 1/2`
/// (docs/model.md section 1).
pub const Q_DISK: f64 = 0.5;

/// One disk: shape (a parry2d [`Ball`]), position, velocity, spin and mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// The shape; its radius is the disk's radius, m.
    pub ball: Ball,
    /// Position of the centre, m.
    pub pos: Vec2,
    /// Velocity, m/s.
    pub vel: Vec2,
    /// Angular velocity (z component, counter-clockwise positive), rad/s.
    pub spin: f64,
    /// Mass, kg (per unit length of cylinder, see the crate docs).
    pub mass: f64,
}

impl Disk {
    /// A disk at rest.
    pub fn new(pos: Vec2, radius: f64, mass: f64) -> Self {
        Self {
            ball: Ball::new(radius),
            pos,
            vel: Vec2::ZERO,
            spin: 0.0,
            mass,
        }
    }

    /// A disk at rest whose mass is `density * pi * radius^2` (a cylinder of
    /// unit length; `density` in kg/m^3 gives kg/m).
    pub fn with_density(pos: Vec2, radius: f64, density: f64) -> Self {
        Self::new(
            pos,
            radius,
            density * std::f64::consts::PI * radius * radius,
        )
    }

    /// The same disk with velocity `vel`.
    pub fn with_vel(mut self, vel: Vec2) -> Self {
        self.vel = vel;
        self
    }

    /// The same disk with spin `spin`.
    pub fn with_spin(mut self, spin: f64) -> Self {
        self.spin = spin;
        self
    }

    /// Radius, m.
    pub fn radius(&self) -> f64 {
        self.ball.radius
    }

    /// Moment of inertia `q m a^2`, kg m^2.
    pub fn inertia(&self) -> f64 {
        Q_DISK * self.mass * self.ball.radius * self.ball.radius
    }

    /// Translational plus rotational kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.vel.length_squared() + 0.5 * self.inertia() * self.spin * self.spin
    }
}
