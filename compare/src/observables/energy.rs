//! Energies: translational, rotational, potential and dissipated.
//!
//! `E_trans = sum m v^2 / 2`, `E_rot = sum q m a^2 w^2 / 2` (`q = 1/2`,
//! docs/model.md section 1), `E_pot = - sum m g . r` (so with `g = (0, -g)` it is
//! `sum m g y`, zero at height 0; the pipe-fall scenario puts height 0 at the
//! removed bottom), and the dissipated energy is the sum of the
//! `energy_lost` of every collision record (docs/model.md section 3, `dE`).
//! Energy conservation reads `E_trans + E_rot + E_pot + E_diss = const` for
//! the disks present; a disk that leaves takes its energy with it.

use scene::{Snapshot, Vec2, Q_DISK};

/// The mechanical energies of a snapshot, J (per unit length of cylinder).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energies {
    /// `sum m v^2 / 2`, J.
    pub translational: f64,
    /// `sum q m a^2 w^2 / 2`, J.
    pub rotational: f64,
    /// `- sum m g . r`, J.
    pub potential: f64,
}

impl Energies {
    /// The energies of `snap` under gravity `g`.
    pub fn of(snap: &Snapshot, g: Vec2) -> Self {
        let mut e = Self::default();
        for k in 0..snap.len() {
            let (m, a, w) = (snap.mass[k], snap.radius[k], snap.spin[k]);
            e.translational += 0.5 * m * snap.vel[k].length_squared();
            e.rotational += 0.5 * Q_DISK * m * a * a * w * w;
            e.potential -= m * g.dot(snap.pos[k]);
        }
        e
    }

    /// Kinetic energy, translational plus rotational, J.
    pub fn kinetic(&self) -> f64 {
        self.translational + self.rotational
    }

    /// Kinetic plus potential, J.
    pub fn mechanical(&self) -> f64 {
        self.kinetic() + self.potential
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn energies_of_two_disks() {
        let s = Snapshot {
            time: 0.0,
            id: vec![0, 1],
            pos: vec![Vec2::new(0.0, 2.0), Vec2::new(5.0, -1.0)],
            vel: vec![Vec2::new(3.0, 4.0), Vec2::ZERO],
            spin: vec![0.0, 10.0],
            radius: vec![0.1, 0.2],
            mass: vec![2.0, 1.0],
        };
        let e = Energies::of(&s, Vec2::new(0.0, -9.81));
        assert_relative_eq!(e.translational, 0.5 * 2.0 * 25.0);
        assert_relative_eq!(e.rotational, 0.5 * 0.5 * 1.0 * 0.04 * 100.0);
        assert_relative_eq!(e.potential, 2.0 * 9.81 * 2.0 - 1.0 * 9.81 * 1.0);
        assert_relative_eq!(e.mechanical(), 25.0 + 1.0 + 39.24 - 9.81);
    }
}
