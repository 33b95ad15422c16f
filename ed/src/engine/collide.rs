//! The collision handlers: a pair, a flat wall, a wall disk, and an exit
//! through the outflow level. Walton's rule ([`crate::rules`],
//! docs/model.md section 3) with the TC model (section 4) and the TC lift
//! for sustained contact with immobile partners (docs/ed.md "Sustained
//! contact with immobile partners"), the counters, the collision record,
//! and the re-prediction of the disks involved.

use scene::{CollisionRecord, Material, Partner, Vec2};

use super::frame::{fly, min_image};
use super::state::{Crossing, Engine, Kin, Pending, Props};
use crate::queue::EventQueue;
use crate::rules::{self, Body};
use crate::{EdError, Observer};

impl Engine {
    pub(super) fn collide_pair(
        &mut self,
        i: usize,
        j: usize,
        obs: &mut impl Observer,
    ) -> Result<(), EdError> {
        // Both records borrowed once (one range check for the pair): the
        // operations of `advance` and `body` on them.
        let (now, g, half_g, t_c) = (self.now, self.g, self.half_g, self.params.t_c);
        let (Ok([ki, kj]), Ok([pi, pj])) = (
            self.kin.get_disjoint_mut([i, j]),
            self.props.get_disjoint_mut([i, j]),
        ) else {
            // Only a disk named as its own partner (a corrupted
            // checkpoint can say so): the collision along a zero normal
            // would leave NaN velocities, so the same error.
            return Err(EdError::NonFinite {
                what: "state after a collision",
                particle: self.id(i),
                time: self.now,
            });
        };
        for k in [&mut *ki, &mut *kj] {
            (k.pos, k.vel) = fly::<true>(k, now, g, half_g);
            k.t = now;
        }
        let dr = min_image(&self.grid, ki.pos - kj.pos);
        let normal = dr / dr.length();
        let m = tc_material(self.disk_material, t_c, now, [&*pi, &*pj]);
        let o = rules::pair(normal, &body_of(ki, pi), &body_of(kj, pj), &m);
        ki.vel = o.i.vel;
        kj.vel = o.j.vel;
        pi.spin = o.i.spin;
        pj.spin = o.j.spin;
        debug_assert!(
            {
                let s = ki.radius + kj.radius;
                s - dr.length() <= 1e-8 * s
            },
            "pair {i}-{j} overlaps by more than 1e-8 of contact after a collision at t = {now}"
        );
        // `check_finite` of both, and their scene ids, from the borrowed
        // records.
        let finite =
            |k: &Kin, p: &Props| k.pos.is_finite() && k.vel.is_finite() && p.spin.is_finite();
        let ok = [finite(ki, pi), finite(kj, pj)];
        let (a, b) = (ki.id as usize, kj.id as usize);
        let (pos_a, pos_b) = (ki.pos, kj.pos);
        for (k, p) in [(ki, pi), (kj, pj)] {
            k.version = k.version.wrapping_add(1);
            p.collisions += 1;
            p.last = now;
        }
        self.stats.pair_collisions += 1;
        if ok != [true, true] {
            self.check_finite(i)?;
            self.check_finite(j)?;
        }
        // The record names the lower scene index first (the partner got
        // the opposite impulse, and the normal points the other way): the
        // same record whichever of the two held the event, so it does not
        // depend on the engine's own numbering.
        let (first, second, normal, impulse, pos) = if a < b {
            (a, b, normal, o.impulse, pos_a)
        } else {
            (b, a, -normal, -o.impulse, pos_b)
        };
        obs.on_collision(&CollisionRecord {
            time: self.now,
            i: first,
            partner: Partner::Disk(second),
            normal,
            impulse,
            pos: Some(self.grid.wrap(pos)),
            energy_lost: o.energy_lost,
        });
        self.predict(i)?;
        self.predict(j)?;
        self.prefetch_partner();
        Ok(())
    }

    pub(super) fn collide_wall(
        &mut self,
        i: usize,
        w: usize,
        obs: &mut impl Observer,
    ) -> Result<(), EdError> {
        self.advance(i);
        let normal = self.walls[w].normal;
        debug_assert!(
            {
                let a = self.kin[i].radius;
                let gap = normal.dot(self.kin[i].pos) - self.walls[w].offset - a;
                -gap <= 1e-8 * a
            },
            "disk {i} crosses wall {w} by more than 1e-8 of its radius at a collision at t = {}",
            self.now
        );
        self.collide_immobile(i, w, normal, obs)
    }

    /// Collision of disk `i`, brought up to date, with an immobile partner
    /// of wall `w` (the wall itself or one of its wall disks) along
    /// `normal` (from the partner to the disk): Walton's wall rule with
    /// the wall's material and the TC model, the TC lift, the counters,
    /// the record (as a collision with wall `w`), and `i`'s re-prediction.
    pub(super) fn collide_immobile(
        &mut self,
        i: usize,
        w: usize,
        normal: Vec2,
        obs: &mut impl Observer,
    ) -> Result<(), EdError> {
        let m = tc_material(
            self.walls[w].material,
            self.params.t_c,
            self.now,
            [&self.props[i]],
        );
        let o = rules::wall(normal, &self.body(i), &m);
        self.kin[i].vel = o.i.vel;
        self.props[i].spin = o.i.spin;
        let (lift, gained) = self.tc_lift(i, normal);
        self.kin[i].version = self.kin[i].version.wrapping_add(1);
        self.props[i].collisions += 1;
        self.props[i].last = self.now;
        self.stats.wall_collisions += 1;
        self.check_finite(i)?;
        obs.on_collision(&CollisionRecord {
            time: self.now,
            i: self.id(i),
            partner: Partner::Wall(w),
            normal,
            impulse: o.impulse + lift,
            pos: Some(self.grid.wrap(self.kin[i].pos)),
            energy_lost: o.energy_lost - gained,
        });
        self.predict(i)
    }

    /// The TC model's floor on the separation speed from an immobile
    /// partner (flat wall or wall disk), applied after the collision rule:
    /// with `t_c > 0` and a gravity component `g_n = g . n < 0` pressing
    /// the disk into the partner, the normal velocity leaves at least
    /// `v_min = |g_n| t_c`, so the disk comes back `2 v_min / |g_n| = 2 t_c`
    /// later (longer on a convex wall disk), clear of the TC threshold `t_c`
    /// by far more than round-off: a sustained contact becomes bounces of
    /// period `2 t_c`, each one dissipative with Coulomb friction, whose
    /// normal impulses (rule plus lift, `2 m v_min` per period) carry the
    /// weight `m |g_n|` on average (docs/ed.md "Sustained contact with
    /// immobile partners"). Sets the velocity of `i` and returns the extra
    /// impulse on `i` and the kinetic energy it adds,
    /// `m (v_min^2 - v_n^2) / 2 <= m v_min^2 / 2`; `(0, 0)` when nothing
    /// changes (TC off, `g_n >= 0`, or `v_n >= v_min` already).
    pub(super) fn tc_lift(&mut self, i: usize, normal: Vec2) -> (Vec2, f64) {
        let t_c = self.params.t_c;
        let g_n = self.g.dot(normal);
        if !(t_c > 0.0 && g_n < 0.0) {
            return (Vec2::ZERO, 0.0);
        }
        let v_min = -g_n * t_c;
        let v_n = self.kin[i].vel.dot(normal);
        if v_n >= v_min {
            return (Vec2::ZERO, 0.0);
        }
        let m = self.props[i].mass;
        self.kin[i].vel += (v_min - v_n) * normal;
        (
            m * (v_min - v_n) * normal,
            0.5 * m * (v_min * v_min - v_n * v_n),
        )
    }

    pub(super) fn exit(&mut self, i: usize, obs: &mut impl Observer) {
        if self.lists {
            self.unlink(i);
        }
        self.cell_remove(i);
        self.active[i] = false;
        self.kin[i].version = self.kin[i].version.wrapping_add(1);
        self.n_active -= 1;
        self.sched[i].pend = Pending::NONE;
        self.sched[i].cross = Crossing::NONE;
        self.queue.set(i, f64::INFINITY);
        self.stats.exits += 1;
        obs.on_exit(self.id(i), self.now);
    }

    pub(super) fn body(&self, i: usize) -> Body {
        body_of(&self.kin[i], &self.props[i])
    }

    /// Collision of disk `i` with wall disk `k`: Walton's wall rule along
    /// the line of centres, the wall's material, the TC model.
    pub(super) fn collide_wall_disk(
        &mut self,
        i: usize,
        k: usize,
        obs: &mut impl Observer,
    ) -> Result<(), EdError> {
        self.advance(i);
        let wd = self.wall_disks.disks[k];
        let w = wd.wall;
        let dr = self.min_image(self.kin[i].pos - wd.pos);
        let normal = dr / dr.length();
        debug_assert!(
            {
                let s = self.kin[i].radius + wd.radius();
                s - dr.length() <= 1e-8 * s
            },
            "disk {i} overlaps wall disk {k} by more than 1e-8 of contact at a collision at t = {}",
            self.now
        );
        self.stats.wall_disk_collisions += 1;
        self.collide_immobile(i, w, normal, obs)
    }
}

/// What the collision rules need of a disk, from its two records.
#[inline(always)]
pub(super) fn body_of(k: &Kin, p: &Props) -> Body {
    Body {
        vel: k.vel,
        spin: p.spin,
        mass: p.mass,
        radius: k.radius,
    }
}

/// The TC model (docs/model.md section 4): elastic and smooth if any of the
/// colliding disks collided less than `t_c` ago, else `m`.
#[inline(always)]
pub(super) fn tc_material<const K: usize>(
    m: Material,
    t_c: f64,
    now: f64,
    disks: [&Props; K],
) -> Material {
    if t_c > 0.0 && disks.iter().any(|p| now - p.last < t_c) {
        Material::ELASTIC_SMOOTH
    } else {
        m
    }
}
