//! Velocity rescaling: a system event that multiplies every active disk's
//! velocity and spin by one factor (the rescaling thermostat of DynamO's
//! habit: a thermostat is an ordinary action between events), or only the
//! velocities' fluctuations about their mass-weighted mean
//! ([`Engine::scale_fluctuations`]), which leaves the total momentum alone:
//! a rescaling of the whole velocity would give a pile resting on a wall
//! an impulse `(factor - 1) P` whenever its momentum `P` is not zero, a
//! force that does not come from any collision.
//!
//! Kinetic energy scales by the factor squared, translational and
//! rotational alike, so a driven steady state (a dissipative gas held at a
//! constant granular temperature) is one call per interval. Every disk is
//! first brought up to the current time (its free flight, docs/model.md
//! section 2), then scaled, then every disk is predicted anew, so no event
//! predicted with the old velocities survives.

use scene::Vec2;

use super::state::Engine;
use crate::EdError;

impl Engine {
    /// Multiplies every active disk's velocity and spin by `factor` (finite,
    /// `> 0`) at the current time and re-predicts every disk. Collision
    /// counts and last-collision times (the TC model) are kept.
    pub fn scale_velocities(&mut self, factor: f64) -> Result<(), EdError> {
        self.rescale(factor, false).map(|_| ())
    }

    /// Multiplies every active disk's velocity relative to the
    /// mass-weighted mean velocity `u` of the active disks, `v -> u + factor
    /// (v - u)`, and its spin, by `factor` (finite, `> 0`) at the current
    /// time, and re-predicts every disk. The total momentum is unchanged.
    /// Returns `u`, m/s.
    pub fn scale_fluctuations(&mut self, factor: f64) -> Result<Vec2, EdError> {
        self.rescale(factor, true)
    }

    /// Both rescalings: about the mean velocity (returned) or about zero.
    fn rescale(&mut self, factor: f64, about_mean: bool) -> Result<Vec2, EdError> {
        if !(factor > 0.0 && factor.is_finite()) {
            return Err(EdError::Param {
                param: "velocity scale factor",
                value: factor,
                expected: "a finite factor > 0",
            });
        }
        let n = self.props.len();
        let (mut m, mut p) = (0.0, Vec2::ZERO);
        for i in 0..n {
            if self.active[i] {
                self.advance(i);
                m += self.props[i].mass;
                p += self.props[i].mass * self.kin[i].vel;
            }
        }
        let u = if about_mean && m > 0.0 {
            p / m
        } else {
            Vec2::ZERO
        };
        for i in 0..n {
            if !self.active[i] {
                continue;
            }
            // About zero exactly `v * factor` (the sign of a zero component
            // kept), as before the mean-velocity variant existed.
            self.kin[i].vel = if about_mean {
                u + factor * (self.kin[i].vel - u)
            } else {
                self.kin[i].vel * factor
            };
            self.props[i].spin *= factor;
            self.kin[i].version = self.kin[i].version.wrapping_add(1);
        }
        for i in 0..n {
            if self.active[i] {
                self.predict(i)?;
            }
        }
        Ok(u)
    }
}
