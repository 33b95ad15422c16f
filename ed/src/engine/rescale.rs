//! Velocity rescaling: a system event that multiplies every active disk's
//! velocity and spin by one factor (the rescaling thermostat of DynamO's
//! habit: a thermostat is an ordinary action between events).
//!
//! Kinetic energy scales by the factor squared, translational and
//! rotational alike, so a driven steady state (a dissipative gas held at a
//! constant granular temperature) is one call per interval. Every disk is
//! first brought up to the current time (its free flight, physics.md
//! section 2), then scaled, then every disk is predicted anew, so no event
//! predicted with the old velocities survives.

use super::*;

impl Engine {
    /// Multiplies every active disk's velocity and spin by `factor` (finite,
    /// `> 0`) at the current time and re-predicts every disk. Collision
    /// counts and last-collision times (the TC model) are kept.
    pub fn scale_velocities(&mut self, factor: f64) -> Result<(), EdError> {
        if !(factor > 0.0 && factor.is_finite()) {
            return Err(EdError::Param {
                param: "velocity scale factor",
                value: factor,
                expected: "a finite factor > 0",
            });
        }
        let n = self.props.len();
        for i in 0..n {
            if !self.active[i] {
                continue;
            }
            self.advance(i);
            self.kin[i].vel *= factor;
            self.props[i].spin *= factor;
            self.kin[i].version = self.kin[i].version.wrapping_add(1);
        }
        for i in 0..n {
            if self.active[i] {
                self.predict(i)?;
            }
        }
        Ok(())
    }
}
