//! The evaluation of the contacts at each step: the force loop over the
//! candidate pairs, the contact law applied to those that touch with the
//! edge corrections of the integrator (see the module above), and the work
//! of the kicks that the dissipated-energy bookkeeping sums.

use super::{Acc, Body, Contact, KickSums, Kin, Pair, Soft, WallDiskGeom, WallGeom};
use crate::detect::Other;
use crate::law::ContactLaw;
use crate::observer::Stats;
use scene::Vec2;

/// Minimum-image separation in a cell of size `size`, periodic along the
/// directions of `periodic`.
#[inline(always)]
fn min_image(mut d: Vec2, periodic: [bool; 2], size: Vec2) -> Vec2 {
    if periodic[0] {
        d.x -= size.x * (d.x / size.x).round();
    }
    if periodic[1] {
        d.y -= size.y * (d.y / size.y).round();
    }
    d
}

/// The kinetic energy a kick by force `f` (tangential part `ft`, torque
/// `-a f_t` on either disk) for `dt/2` gave the pair: `P . (v_a + v_b) / 2`,
/// exact for a kick. `si`: disk `i`'s velocity and spin summed over the
/// kick, `ri` its radius; `other`: the same of the partner disk (none for a
/// wall or a wall disk).
#[inline(always)]
fn kick_work(
    half: f64,
    (f, ft): (Vec2, f64),
    (ri, si): (f64, (Vec2, f64)),
    other: Option<(f64, (Vec2, f64))>,
) -> f64 {
    let mut p = f.dot(si.0) - ri * ft * si.1;
    if let Some((rj, sj)) = other {
        p += -f.dot(sj.0) - rj * ft * sj.1;
    }
    0.5 * p * half
}

/// The work of a contact's last closing kick, whose velocities after it are
/// those of `body` now (from `v(n-1/2)` to `v(n)`: between steps, or once
/// a step's closing kick is done).
pub(super) fn closing_work(
    half: f64,
    body: &[Body],
    kin: &[Kin],
    i: usize,
    partner: Other,
    close: (Vec2, f64),
) -> f64 {
    let sum = |k: usize| {
        let b = &body[k];
        (kin[k].radius, (b.vel_half + b.vel, b.spin_half + b.spin))
    };
    let other = match partner {
        Other::Disk(j) => Some(sum(j)),
        Other::Wall(_) | Other::WallDisk(_) => None,
    };
    kick_work(half, close, sum(i), other)
}

/// The work of the kicks of a live contact so far: the last step's closing
/// kick (from `v(n-1/2)` to `v(n)`) and this step's opening one (`v(n)` to
/// `v(n+1/2)`).
#[inline(always)]
pub(super) fn pending_work(
    half: f64,
    c: &Contact,
    ri: f64,
    si: &KickSums,
    other: Option<(f64, &KickSums)>,
) -> f64 {
    kick_work(
        half,
        c.close_prev,
        (ri, si.before),
        other.map(|(r, s)| (r, s.before)),
    ) + kick_work(
        half,
        (c.f_prev, c.fnt_prev.1),
        (ri, si.opening),
        other.map(|(r, s)| (r, s.opening)),
    )
}

/// What the evaluation of one contact reads: the disks, the partners, the
/// laws and the step.
struct Frame<'a> {
    kin: &'a [Kin],
    body: &'a [Body],
    sums: &'a [KickSums],
    walls: &'a [WallGeom],
    wall_disks: &'a [WallDiskGeom],
    disk_law: &'a ContactLaw,
    wall_laws: &'a [ContactLaw],
    periodic: [bool; 2],
    size: Vec2,
    dt: f64,
    half: f64,
    time: f64,
    edge: bool,
}

/// A pair's geometry and relative motion at the current positions: disk
/// `i` (radius `ri`), the partner disk `j` (none for a wall or a wall disk),
/// the normal `n` towards `i` and the tangent `t`, the overlap, the normal
/// and tangential contact velocities, and the law.
#[derive(Clone, Copy)]
struct At<'a> {
    i: usize,
    ri: f64,
    j: Option<usize>,
    n: Vec2,
    t: Vec2,
    delta: f64,
    vn: f64,
    vt: f64,
    law: &'a ContactLaw,
}

impl Frame<'_> {
    /// The minimum image of separation `d`; `PERIODIC`: whether the cell
    /// is periodic in any direction (if not, `d` itself).
    #[inline(always)]
    fn separation<const PERIODIC: bool>(&self, d: Vec2) -> Vec2 {
        if PERIODIC {
            min_image(d, self.periodic, self.size)
        } else {
            d
        }
    }

    /// Velocity and spin of disk `k` as the dashpots see them: the
    /// predicted ones, or the initial ones at t = 0 (`INIT`).
    #[inline(always)]
    fn velocity<const INIT: bool>(&self, k: usize) -> (Vec2, f64) {
        if INIT {
            (self.body[k].vel, self.body[k].spin)
        } else {
            (self.kin[k].vel_p, self.kin[k].spin_p)
        }
    }

    /// Evaluates pair `p` with history `c`, which touches or did at the
    /// last step: its forces into `acc`; a contact that begins starts its
    /// history, one that ended goes to `finishing`.
    #[inline(never)]
    fn contact<const INIT: bool, const PERIODIC: bool>(
        &self,
        p: &mut Pair,
        c: &mut Contact,
        acc: &mut [Acc],
        finishing: &mut Vec<(u32, Other, Contact, f64)>,
        stats: &mut Stats,
    ) {
        let kin = self.kin;
        let i = p.i as usize;
        let ki = &kin[i];
        let (vi, wi) = self.velocity::<INIT>(i);
        let ri = ki.radius;
        // Geometry: normal, overlap, partner velocity and spin term.
        let (n, delta, vj, rwj, law, j) = match p.partner {
            Other::Disk(j) => {
                let kj = &kin[j];
                let d = self.separation::<PERIODIC>(ki.pos - kj.pos);
                let s = ri + kj.radius;
                let dist = d.length_squared().sqrt();
                let (vj, wj) = self.velocity::<INIT>(j);
                (
                    d / dist,
                    s - dist,
                    vj,
                    kj.radius * wj,
                    self.disk_law,
                    Some(j),
                )
            }
            Other::Wall(w) => {
                let g = &self.walls[w];
                let dist = g.normal.dot(ki.pos - g.point);
                (
                    g.normal,
                    ri - dist,
                    Vec2::ZERO,
                    0.0,
                    &self.wall_laws[w],
                    None,
                )
            }
            Other::WallDisk(k) => {
                // A disk that never moves nor spins, with its wall's law.
                let g = &self.wall_disks[k];
                let d = self.separation::<PERIODIC>(ki.pos - g.pos);
                let s = ri + g.radius;
                let dist = d.length_squared().sqrt();
                (
                    d / dist,
                    s - dist,
                    Vec2::ZERO,
                    0.0,
                    &self.wall_laws[g.wall],
                    None,
                )
            }
        };
        let t = Vec2::new(-n.y, n.x);
        let vc = vi - vj - (ri * wi + rwj) * t;
        let at = At {
            i,
            ri,
            j,
            n,
            t,
            delta,
            vn: vc.dot(n),
            vt: vc.dot(t),
            law,
        };
        if delta > 0.0 {
            self.touch::<INIT>(&at, p, c, acc, stats);
        } else if p.live {
            self.release(&at, p, c, acc, finishing);
        }
    }

    /// The force of a pair that touches (`at.delta > 0`), into `acc`; its
    /// history `c` starts if the contact begins (then counted in `stats`),
    /// advances otherwise.
    #[inline(always)]
    fn touch<const INIT: bool>(
        &self,
        at: &At,
        p: &mut Pair,
        c: &mut Contact,
        acc: &mut [Acc],
        stats: &mut Stats,
    ) {
        let (dt, half, time, edge) = (self.dt, self.half, self.time, self.edge);
        let At {
            i,
            ri,
            j,
            n,
            t,
            delta,
            vn,
            vt,
            law,
        } = *at;
        let other = j.map(|j| (self.kin[j].radius, &self.sums[j]));
        let (onset, tau, xi) = if p.live {
            (false, dt, c.xi + half * (c.vt_prev + vt))
        } else {
            let tau = if INIT {
                0.0
            } else if vn < 0.0 {
                (delta / -vn).min(dt)
            } else {
                dt
            };
            stats.contacts_begun += 1;
            *c = Contact {
                t_start: time - tau,
                normal_start: n,
                normal: n,
                overlap: delta,
                vt_prev: vt,
                ..Contact::default()
            };
            p.live = true;
            (true, tau, vt * tau)
        };
        let f = law.force(p.m_ij, delta, vn, vt, xi);
        let force = f.f_n * n + f.f_t * t;
        let (fn_c, ft_c) = if !edge || INIT {
            (f.f_n, f.f_t)
        } else if onset {
            let wgt = 2.0 * tau / dt - 1.0;
            (f.f_n + wgt * f.edge_n, f.f_t + wgt * f.edge_t)
        } else if c.margin_prev >= 0.0 && f.margin < 0.0 {
            // Stick turned to slip a time `s` into the step. The
            // tangential force jumps there when the cap collapses
            // (F_n -> 0 at the end of a contact, large mu): close with
            // the impulse of the force held at its old value for `s`
            // and at its new one after.
            let s = dt * c.margin_prev / (c.margin_prev - f.margin);
            let (old, new) = (c.fnt_prev.1, f.f_t);
            (
                f.f_n,
                old * (2.0 * s / dt - 1.0) + 2.0 * new * (1.0 - s / dt),
            )
        } else {
            (f.f_n, f.f_t)
        };
        let force_c = fn_c * n + ft_c * t;
        let ai = &mut acc[i];
        ai.force += force;
        ai.torque -= ri * f.f_t;
        ai.force_c += force_c;
        ai.torque_c -= ri * ft_c;
        if let Some(j) = j {
            let rj = self.kin[j].radius;
            let aj = &mut acc[j];
            aj.force -= force;
            aj.torque -= rj * f.f_t;
            aj.force_c -= force_c;
            aj.torque_c -= rj * ft_c;
        }
        if !INIT {
            c.impulse += (c.f_prev + force_c) * half;
            c.work += pending_work(half, c, ri, &self.sums[i], other);
            c.close_prev = (force_c, ft_c);
            c.steps += 1;
        }
        c.f_prev = force;
        c.edge_prev = (f.edge_n, f.edge_t);
        c.fnt_prev = (f.f_n, f.f_t);
        c.margin_prev = f.margin;
        c.vt_prev = vt;
        c.xi = f.xi;
        c.normal = n;
        c.overlap = delta;
        c.max_overlap = c.max_overlap.max(delta);
    }

    /// The last (closing) kick of a contact whose overlap closed during this
    /// step, into `acc`; its history goes to `finishing`, where its work
    /// waits for the velocities after the kick.
    #[inline(always)]
    fn release(
        &self,
        at: &At,
        p: &mut Pair,
        c: &mut Contact,
        acc: &mut [Acc],
        finishing: &mut Vec<(u32, Other, Contact, f64)>,
    ) {
        let (dt, half, time, edge) = (self.dt, self.half, self.time, self.edge);
        let At {
            i,
            ri,
            j,
            delta,
            vn,
            ..
        } = *at;
        let other = j.map(|j| (self.kin[j].radius, &self.sums[j]));
        p.live = false;
        let mut c = *c;
        // The overlap closed during this step, `tau_out` ago.
        let tau_out = if vn > 0.0 { (-delta / vn).min(dt) } else { 0.0 };
        let wgt = if edge {
            2.0 * (dt - tau_out) / dt - 1.0
        } else {
            0.0
        };
        let tp = Vec2::new(-c.normal.y, c.normal.x);
        // The normal force's jump is its edge (dashpot) value; the
        // tangential force is released whole (its spring need not be
        // relaxed when the overlap closes).
        let (en, et) = (c.edge_prev.0, c.fnt_prev.1);
        let force_c = wgt * (en * c.normal + et * tp);
        let ai = &mut acc[i];
        ai.force_c += force_c;
        ai.torque_c -= ri * wgt * et;
        if let Some(j) = j {
            let aj = &mut acc[j];
            aj.force_c -= force_c;
            aj.torque_c -= self.kin[j].radius * wgt * et;
        }
        c.impulse += (c.f_prev + force_c) * half;
        c.work += pending_work(half, &c, ri, &self.sums[i], other);
        c.close_prev = (force_c, wgt * et);
        finishing.push((p.i, p.partner, c, time - tau_out));
    }
}

impl Soft {
    /// Evaluates every contact at the current positions: opening forces into
    /// `force`/`torque`, closing forces (with the edge corrections) into
    /// `force_c`/`torque_c`, and the contacts that ended into `finishing`.
    /// `INIT`: the state at t = 0, no step to close (the velocities are the
    /// initial ones, not predicted).
    pub(super) fn forces<const INIT: bool>(&mut self) {
        if self.periodic[0] || self.periodic[1] {
            self.forces_in::<INIT, true>();
        } else {
            self.forces_in::<INIT, false>();
        }
    }

    /// [`Soft::forces`] in a cell periodic in some direction or in none
    /// (`PERIODIC`).
    fn forces_in<const INIT: bool, const PERIODIC: bool>(&mut self) {
        for &k in &self.alive_ids {
            self.acc[k] = Acc::default();
        }
        let Self {
            kin,
            acc,
            body,
            sums,
            pairs,
            hist,
            walls,
            wall_disks,
            disk_law,
            wall_laws,
            finishing,
            stats,
            ..
        } = self;
        let frame = Frame {
            kin,
            body,
            sums,
            walls,
            wall_disks,
            disk_law,
            wall_laws,
            periodic: self.periodic,
            size: self.size,
            dt: self.dt,
            half: 0.5 * self.dt,
            time: self.time,
            edge: self.edge,
        };
        let hist = &mut hist[..pairs.len()];
        for (idx, p) in pairs.iter_mut().enumerate() {
            // Most candidates do not touch: tell them apart with the
            // positions alone (the comparisons of the full evaluation, so
            // that it takes every pair this one lets through).
            if !p.live {
                let ki = &kin[p.i as usize];
                let apart = match p.partner {
                    Other::Disk(j) => {
                        let kj = &kin[j];
                        let d = frame.separation::<PERIODIC>(ki.pos - kj.pos);
                        let s = ki.radius + kj.radius;
                        d.length_squared() >= s * s
                    }
                    Other::Wall(w) => {
                        let g = &walls[w];
                        g.normal.dot(ki.pos - g.point) >= ki.radius
                    }
                    Other::WallDisk(k) => {
                        let g = &wall_disks[k];
                        let d = frame.separation::<PERIODIC>(ki.pos - g.pos);
                        let s = ki.radius + g.radius;
                        d.length_squared() >= s * s
                    }
                };
                if apart {
                    continue;
                }
            }
            frame.contact::<INIT, PERIODIC>(p, &mut hist[idx], acc, finishing, stats);
        }
    }
}
