//! Step 2 of a polydisperse pipe packing: the frictionless relaxation. Soft
//! disks brought to rest under gravity by FIRE (Bitzek et al., PRL 97,
//! 170201 (2006)), then unloaded without gravity until the overlaps that
//! carried the weight are below [`UNLOAD_OVERLAP`] (the module header of
//! `crate::packing`).

use super::lift::{drop_down, lift};
use crate::error::PackingError;
use crate::{Vec2, WallDisk};
use std::f64::consts::TAU;

/// What the frictionless relaxation of a polydisperse packing did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxation {
    /// FIRE steps of the loaded stage (full gravity).
    pub load_steps: usize,
    /// Largest net force on any disk at the end of the loaded stage, in units
    /// of the weight `m0 g` of a disk of diameter `d0`.
    pub residual_force: f64,
    /// Largest overlap at the end of the loaded stage, relative to the
    /// contact distance (sum of radii; radius for a wall).
    pub loaded_overlap: f64,
    /// FIRE steps of the unloading stage (no gravity).
    pub unload_steps: usize,
    /// Largest overlap at the end of the unloading stage, relative.
    pub unloaded_overlap: f64,
    /// Whether both stages met their criteria ([`SETTLE_FORCE_TOL`],
    /// [`UNLOAD_OVERLAP`]) within [`SETTLE_MAX_STEPS`] each. If not, the
    /// packing is still valid (the final lift removes every overlap), only
    /// looser.
    pub converged: bool,
    /// Largest distance a disk was lifted to clear the last overlaps, m.
    pub max_lift_m: f64,
    /// Largest distance a disk then dropped to rest on what is below it, m.
    pub max_drop_m: f64,
}

/// Stiffness of the soft contacts of the relaxation per unit of column
/// weight: `k = SETTLE_STIFFNESS W`, `W = sum m_i / (L / d0)` the weight of
/// the pile per diameter of pipe width (in `m0 g`, `m0` the mass of a disk of
/// diameter `d0`; at least 1), `k` in `m0 g / d0`. Overlaps at the bottom
/// then scale as `W / k` whatever the height of the pile: for the default
/// pile (`W` about 80, `k` about 3e3) the largest reach 10-15 % of a
/// contact distance, in the strongest force chains (seeds 1-10). Soft enough
/// for the pile to rearrange and compact (slightly denser, by 0.001-0.003,
/// than with 3x stiffer contacts); stiff enough to keep its structure.
pub const SETTLE_STIFFNESS: f64 = 40.0;

/// The loaded stage has converged when no disk feels a net force above this,
/// in units of `m0 g`.
pub const SETTLE_FORCE_TOL: f64 = 1e-2;

/// The unloading stage stops when no overlap exceeds this fraction of its
/// contact distance. The final lift then moves disks by about this fraction
/// of a diameter per layer.
pub const UNLOAD_OVERLAP: f64 = 1e-4;

/// Each relaxation stage stops after this many steps even if not converged.
pub const SETTLE_MAX_STEPS: usize = 100_000;

/// Verlet-list skin of the relaxation, in units of `d0`.
const SKIN: f64 = 0.1;

/// When a FIRE stage stops.
#[derive(Clone, Copy)]
enum Stop {
    /// No net force above this (units of `m0 g`).
    Force(f64),
    /// No relative overlap above this.
    Overlap(f64),
}

/// Soft frictionless disks in the pipe, in units of `d0`, `m0` and `m0 g`.
struct SoftPile {
    /// Radii, `d0`.
    a: Vec<f64>,
    /// Masses, `m0`.
    m: Vec<f64>,
    /// Pipe width, `d0`.
    w: f64,
    /// Contact stiffness, `m0 g / d0`.
    k: f64,
    pairs: NeighbourPairs,
    /// The immobile wall disks (positions in `d0`, sorted by height).
    fixed: Vec<Vec2>,
    /// Their radii, `d0`.
    fixed_a: Vec<f64>,
    /// Largest of `fixed_a` (0 without wall disks).
    fixed_a_max: f64,
    /// A disk can touch a wall disk of the left half only if its left edge
    /// is below this (`max x + a` over those wall disks), `d0`.
    left_reach: f64,
    /// ... of the right half only if its right edge is above this, `d0`.
    right_reach: f64,
    /// Contact distances (sums of radii; radii for walls and floor) are
    /// multiplied by this: 1, or `1 + 2 UNLOAD_OVERLAP` while unloading a
    /// pile between rough walls (see [`settle`]).
    inflate: f64,
}

/// Frictionless relaxation of a deposited packing: soft disks (repulsion
/// `k delta` per overlap `delta` with a disk, a side wall or the floor) are
/// brought to rest under gravity by FIRE (Bitzek, Koskinen, Gähler, Moseler,
/// Gumbsch, PRL 97, 170201 (2006); with the half step back on uphill moves of
/// FIRE 2.0, Guénolé et al., Comput. Mater. Sci. 175, 109584 (2020)), then
/// unloaded (gravity off) until the overlaps are below [`UNLOAD_OVERLAP`],
/// then every disk still overlapping is lifted clear ([`lift`]).
pub(super) fn settle(
    radii: &[f64],
    pos: &mut [Vec2],
    width: f64,
    d0: f64,
    fixed: &[WallDisk],
) -> Result<Relaxation, PackingError> {
    let mut pile = SoftPile::new(radii, width, d0, fixed);
    let mut x: Vec<Vec2> = pos.iter().map(|p| *p / d0).collect();
    pile.pairs.build(&x, &pile.a, pile.w);
    let load = pile.fire(&mut x, 1.0, Stop::Force(SETTLE_FORCE_TOL));
    // Between rough walls the unloading works on contacts inflated by
    // 2 UNLOAD_OVERLAP, so the overlaps it leaves are gaps at the true
    // contact distances: the lift then has nothing to clear. (Lifting a disk
    // out of an overlap with a wall disk above it can need a detour of a
    // quarter diameter around a neighbour.)
    if !fixed.is_empty() {
        pile.inflate = 1.0 + 2.0 * UNLOAD_OVERLAP;
    }
    let unload = pile.fire(&mut x, 0.0, Stop::Overlap(UNLOAD_OVERLAP));
    for (p, x) in pos.iter_mut().zip(&x) {
        *p = *x * d0;
    }
    let max_lift_m = lift(radii, pos, width, fixed)?;
    let max_drop_m = drop_down(radii, pos, fixed);
    Ok(Relaxation {
        load_steps: load.steps,
        residual_force: load.force,
        loaded_overlap: load.overlap,
        unload_steps: unload.steps,
        unloaded_overlap: unload.overlap,
        converged: load.converged && unload.converged,
        max_lift_m,
        max_drop_m,
    })
}

/// Pushes apart what overlaps in `pos` without gravity (the unloading
/// stage of [`settle`] alone, contacts inflated by `2 UNLOAD_OVERLAP`),
/// then clears what is left with [`lift`]: for a dilated pile between
/// rough walls, whose disks the dilation pushed into wall disks.
pub(super) fn push_apart(
    radii: &[f64],
    pos: &mut [Vec2],
    width: f64,
    d0: f64,
    fixed: &[WallDisk],
) -> Result<(), PackingError> {
    let mut pile = SoftPile::new(radii, width, d0, fixed);
    pile.inflate = 1.0 + 2.0 * UNLOAD_OVERLAP;
    let mut x: Vec<Vec2> = pos.iter().map(|p| *p / d0).collect();
    pile.pairs.build(&x, &pile.a, pile.w);
    pile.fire(&mut x, 0.0, Stop::Overlap(UNLOAD_OVERLAP));
    for (p, x) in pos.iter_mut().zip(&x) {
        *p = *x * d0;
    }
    lift(radii, pos, width, fixed)?;
    Ok(())
}

impl SoftPile {
    /// The soft pile of disks of radii `radii` in a pipe of width `width`
    /// with the wall disks `fixed`, in units of `d0`; stiffness
    /// [`SETTLE_STIFFNESS`] times the column weight.
    fn new(radii: &[f64], width: f64, d0: f64, fixed: &[WallDisk]) -> Self {
        let a: Vec<f64> = radii.iter().map(|r| r / d0).collect();
        let a_max = a.iter().copied().fold(0.0, f64::max);
        let mut sorted: Vec<&WallDisk> = fixed.iter().collect();
        sorted.sort_by(|p, q| p.pos.y.total_cmp(&q.pos.y));
        let w = width / d0;
        let (mut left_reach, mut right_reach) = (f64::NEG_INFINITY, f64::INFINITY);
        for f in &sorted {
            let (x, r) = (f.pos.x / d0, f.radius() / d0);
            if x < 0.5 * w {
                left_reach = left_reach.max(x + r);
            } else {
                right_reach = right_reach.min(x - r);
            }
        }
        let mut pile = Self {
            m: a.iter().map(|r| 4.0 * r * r).collect(),
            a,
            w,
            k: 0.0,
            pairs: NeighbourPairs::new(2.0 * a_max + SKIN),
            fixed: sorted.iter().map(|f| f.pos / d0).collect(),
            fixed_a: sorted.iter().map(|f| f.radius() / d0).collect(),
            fixed_a_max: sorted.iter().map(|f| f.radius() / d0).fold(0.0, f64::max),
            left_reach,
            right_reach,
            inflate: 1.0,
        };
        let column_weight = pile.m.iter().sum::<f64>() / pile.w;
        pile.k = SETTLE_STIFFNESS * column_weight.max(1.0);
        pile
    }
}

/// How a FIRE stage ended.
struct StageEnd {
    steps: usize,
    force: f64,
    overlap: f64,
    converged: bool,
}

impl SoftPile {
    /// Net force on each disk into `f` (its weight `-gravity m_i y_hat` and
    /// `k delta` from each overlap); returns the largest relative overlap.
    fn forces(&self, x: &[Vec2], gravity: f64, f: &mut [Vec2]) -> f64 {
        let (k, w) = (self.k, self.w);
        let mut worst = 0.0f64;
        for (i, fi) in f.iter_mut().enumerate() {
            let (p, r) = (x[i], self.a[i] * self.inflate);
            let (left, right, floor) = (
                (r - p.x).max(0.0),
                (p.x - (w - r)).max(0.0),
                (r - p.y).max(0.0),
            );
            worst = worst.max(left.max(right).max(floor) / r);
            *fi = Vec2::new(k * (left - right), k * floor - gravity * self.m[i]);
            if p.x - r < self.left_reach || p.x + r > self.right_reach {
                let reach = r + self.fixed_a_max;
                let lo = self.fixed.partition_point(|q| q.y < p.y - reach);
                for (q, &rq) in self.fixed[lo..].iter().zip(&self.fixed_a[lo..]) {
                    if q.y > p.y + reach {
                        break;
                    }
                    let d = p - *q;
                    let s = (self.a[i] + rq) * self.inflate;
                    let r2 = d.length_squared();
                    if r2 < s * s {
                        let dist = r2.sqrt();
                        worst = worst.max((s - dist) / s);
                        *fi += (k * (s - dist) / dist) * d;
                    }
                }
            }
        }
        for &(i, j) in &self.pairs.list {
            let d = x[i] - x[j];
            let s = (self.a[i] + self.a[j]) * self.inflate;
            let r2 = d.length_squared();
            if r2 < s * s {
                let r = r2.sqrt();
                worst = worst.max((s - r) / s);
                let fij = (k * (s - r) / r) * d;
                f[i] += fij;
                f[j] -= fij;
            }
        }
        worst
    }

    /// One FIRE minimisation from rest until `stop` (or
    /// [`SETTLE_MAX_STEPS`]). Standard parameters (Bitzek et al. 2006):
    /// `N_min = 5`, `f_inc = 1.1`, `f_dec = 0.5`, `alpha_start = 0.1`,
    /// `f_alpha = 0.99`; `dt_max` a tenth of the period of the lightest disk
    /// on one contact, semi-implicit Euler steps.
    fn fire(&mut self, x: &mut [Vec2], gravity: f64, stop: Stop) -> StageEnd {
        let n = x.len();
        let m_min = self.m.iter().copied().fold(f64::INFINITY, f64::min);
        let period = TAU * (m_min / self.k).sqrt();
        let (dt_max, n_min, f_inc, f_dec, alpha_start, f_alpha) =
            (0.1 * period, 5, 1.1, 0.5, 0.1, 0.99);
        let (mut dt, mut alpha, mut n_pos) = (0.2 * dt_max, alpha_start, 0usize);
        let mut v = vec![Vec2::ZERO; n];
        let mut f = vec![Vec2::ZERO; n];
        let mut steps = 0;
        loop {
            self.pairs.refresh(x, &self.a, self.w);
            let overlap = self.forces(x, gravity, &mut f);
            // One pass for the largest force, the power F.v and the norms.
            let (mut f_max2, mut power, mut v2, mut f2) = (0.0f64, 0.0, 0.0, 0.0);
            for (f, v) in f.iter().zip(&v) {
                let fl = f.length_squared();
                f_max2 = f_max2.max(fl);
                f2 += fl;
                v2 += v.length_squared();
                power += f.dot(*v);
            }
            let force = f_max2.sqrt();
            let converged = match stop {
                Stop::Force(tol) => force < tol,
                Stop::Overlap(tol) => overlap < tol,
            };
            if converged || steps >= SETTLE_MAX_STEPS {
                return StageEnd {
                    steps,
                    force,
                    overlap,
                    converged,
                };
            }
            steps += 1;
            if power > 0.0 {
                let mix = alpha * (v2 / f2).sqrt();
                for (v, f) in v.iter_mut().zip(&f) {
                    *v = (1.0 - alpha) * *v + mix * *f;
                }
                n_pos += 1;
                if n_pos > n_min {
                    dt = (dt * f_inc).min(dt_max);
                    alpha *= f_alpha;
                }
            } else {
                n_pos = 0;
                dt *= f_dec;
                alpha = alpha_start;
                for (x, v) in x.iter_mut().zip(v.iter_mut()) {
                    *x -= 0.5 * dt * *v;
                    *v = Vec2::ZERO;
                }
            }
            for i in 0..n {
                v[i] += (dt / self.m[i]) * f[i];
                x[i] += dt * v[i];
            }
        }
    }
}

/// A Verlet list: the pairs closer than their contact distance plus
/// [`SKIN`], rebuilt through a linked-cell list whenever a disk has moved
/// half a skin since the last build.
struct NeighbourPairs {
    cell: f64,
    list: Vec<(usize, usize)>,
    at_build: Vec<Vec2>,
    head: Vec<usize>,
    next: Vec<usize>,
}

impl NeighbourPairs {
    fn new(cell: f64) -> Self {
        Self {
            cell,
            list: Vec::new(),
            at_build: Vec::new(),
            head: Vec::new(),
            next: Vec::new(),
        }
    }

    fn refresh(&mut self, x: &[Vec2], a: &[f64], w: f64) {
        let limit = 0.25 * SKIN * SKIN;
        if x.iter()
            .zip(&self.at_build)
            .any(|(p, q)| (*p - *q).length_squared() > limit)
        {
            self.build(x, a, w);
        }
    }

    fn build(&mut self, x: &[Vec2], a: &[f64], w: f64) {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.y), hi.max(p.y))
            });
        let nx = ((w / self.cell).ceil() as usize).max(1);
        let ny = ((hi - lo) / self.cell).floor() as usize + 1;
        let cell = self.cell;
        let coords = |p: Vec2| -> (usize, usize) {
            let cx = ((p.x / cell).floor().max(0.0) as usize).min(nx - 1);
            let cy = (((p.y - lo) / cell).floor().max(0.0) as usize).min(ny - 1);
            (cx, cy)
        };
        self.head.clear();
        self.head.resize(nx * ny, usize::MAX);
        self.next.clear();
        self.next.resize(x.len(), usize::MAX);
        for (i, p) in x.iter().enumerate() {
            let (cx, cy) = coords(*p);
            self.next[i] = self.head[cy * nx + cx];
            self.head[cy * nx + cx] = i;
        }
        self.list.clear();
        for (i, p) in x.iter().enumerate() {
            let (cx, cy) = coords(*p);
            for cy2 in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                for cx2 in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                    let mut j = self.head[cy2 * nx + cx2];
                    while j != usize::MAX {
                        let s = a[i] + a[j] + SKIN;
                        if j > i && (*p - x[j]).length_squared() < s * s {
                            self.list.push((i, j));
                        }
                        j = self.next[j];
                    }
                }
            }
        }
        self.at_build.clear();
        self.at_build.extend_from_slice(x);
    }
}
