//! The integrator's step: the opening kick and drift of every disk, the
//! outflow, the detection when the skin is used up, the forces, the
//! closing kick and the reports (the scheme in the module above).

use super::{KickSums, Soft};
use crate::observer::Observer;
use crate::DemError;
use scene::Vec2;

impl Soft {
    /// The step's opening kick and drift of every live disk (the first
    /// three lines of the integrator above), with the sums of velocities of
    /// its kicks so far; returns the largest squared displacement since the
    /// last detection.
    fn open(&mut self, g: Vec2, half: f64, dt: f64) -> f64 {
        let n = self.kin.len();
        let (kin, body, acc) = (&mut self.kin[..n], &mut self.body[..n], &self.acc[..n]);
        let (sums, alive) = (&mut self.sums[..n], &self.alive[..n]);
        let mut max_disp2: f64 = 0.0;
        for k in 0..n {
            let b = &mut body[k];
            if !alive[k] {
                // A gone disk's half-step copies trade places at every
                // step, as when they were whole arrays swapped (the
                // checkpoint holds both).
                std::mem::swap(&mut b.vel_half, &mut b.vel_half_prev);
                std::mem::swap(&mut b.spin_half, &mut b.spin_half_prev);
                continue;
            }
            let (kin, acc) = (&mut kin[k], &acc[k]);
            let a = acc.force * b.inv_mass + g;
            let alpha = acc.torque * b.inv_inertia;
            let v = b.vel;
            let w = b.spin;
            b.vel_half_prev = b.vel_half;
            b.spin_half_prev = b.spin_half;
            b.vel_old = v;
            b.spin_old = w;
            let vh = v + a * half;
            b.vel_half = vh;
            kin.vel_p = v + a * dt;
            b.vel = vh;
            kin.pos += vh * dt;
            let dk = b.disp + vh * dt;
            b.disp = dk;
            max_disp2 = max_disp2.max(dk.length_squared());
            kin.spin_p = w + alpha * dt;
            let wh = w + alpha * half;
            b.spin = wh;
            b.spin_half = wh;
            sums[k] = KickSums {
                before: (b.vel_half_prev + v, b.spin_half_prev + w),
                opening: (v + vh, w + wh),
            };
        }
        max_disp2
    }

    /// The step's closing kick of every live disk (the integrator's last
    /// line); returns the first disk whose state is no longer finite.
    fn close(&mut self, g: Vec2, half: f64) -> Option<usize> {
        let n = self.kin.len();
        let (kin, body, acc) = (&self.kin[..n], &mut self.body[..n], &self.acc[..n]);
        let alive = &self.alive[..n];
        let mut bad = None;
        for k in 0..n {
            if !alive[k] {
                continue;
            }
            let (b, acc) = (&mut body[k], &acc[k]);
            let v = b.vel + (acc.force_c * b.inv_mass + g) * half;
            b.vel = v;
            let w = b.spin + acc.torque_c * b.inv_inertia * half;
            b.spin = w;
            if bad.is_none() && !(v.is_finite() && w.is_finite() && kin[k].pos.is_finite()) {
                bad = Some(k);
            }
        }
        bad
    }

    pub(crate) fn step(&mut self, obs: &mut impl Observer) -> Result<(), DemError> {
        for s in self.pending.drain(..) {
            obs.on_collision(&s.record());
            obs.on_contact(&s);
        }
        let dt = self.dt;
        let half = 0.5 * dt;
        let g = self.gravity;
        let max_disp2 = self.open(g, half, dt);
        self.stats.steps += 1;
        self.time = self.stats.steps as f64 * dt;

        let mut exits = Vec::new();
        if let Some(y) = self.outflow {
            exits.extend(
                self.alive_ids
                    .iter()
                    .copied()
                    .filter(|&k| self.kin[k].pos.y < y),
            );
            for &k in &exits {
                self.exit(k);
            }
        }

        if max_disp2 > 0.25 * self.skin * self.skin || self.skin == 0.0 {
            self.redetect();
        }
        self.forces::<false>();

        let bad = self.close(g, half);
        self.finish_ended();
        self.stats.contacts_ended += self.ended.len() as u64;
        for s in self.ended.drain(..) {
            obs.on_collision(&s.record());
            obs.on_contact(&s);
        }
        for k in exits {
            obs.on_exit(k, self.time);
        }
        match bad {
            Some(disk) => Err(DemError::NonFinite {
                disk,
                time: self.time,
            }),
            None => Ok(()),
        }
    }
}
