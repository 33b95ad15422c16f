//! Step 1 of a polydisperse pipe packing: the lowest-stable-site deposition
//! (the module header of `crate::packing` gives the method and its sources).
//! Disks are placed one at a time at the lowest site where they rest on two
//! supports (disks, a side wall, the floor) without overlap and stable under
//! gravity without friction; only disks with free room left on their contact
//! circle are searched.

use super::{CONTACT_GAP, TOL};
use crate::error::PackingError;
use crate::grid::HashGrid;
use crate::{Vec2, WallDisk};
use std::f64::consts::{PI, TAU};

/// What a candidate site rests on.
#[derive(Debug, Clone, Copy)]
enum Support {
    Disk(usize),
    Left,
    Right,
    Floor,
}

/// The state of a lowest-stable-site deposition.
struct Deposit<'a> {
    radii: &'a [f64],
    width: f64,
    /// `1 + CONTACT_GAP`.
    g: f64,
    pos: Vec<Vec2>,
    grid: HashGrid,
    /// Placed disks that still have free room on their contact circle.
    active: Vec<usize>,
    is_active: Vec<bool>,
    scratch: Vec<usize>,
}

/// Lowest-stable-site deposition of disks of radii `radii` (placed in that
/// order) into a pipe of width `width` above a floor at `y = 0`, around the
/// immobile disks `fixed` (the wall disks of rough walls; none for flat
/// walls). The fixed disks are placed first (indices `0..m` of the
/// deposition, the moving disks follow) and serve as supports like any
/// other; one becomes a candidate support ("active") once the pile has
/// grown to within reach of it (its centre at most `2 (a_max + r_max)` above
/// the top of the pile, the highest a disk resting on the pile can touch),
/// so the rows above the pile cost nothing. The caller must pass every
/// fixed disk up to that height above the final top.
pub(super) fn deposit(
    radii: &[f64],
    width: f64,
    fixed: &[WallDisk],
) -> Result<Vec<Vec2>, PackingError> {
    let n = radii.len();
    let m = fixed.len();
    let all: Vec<f64> = fixed
        .iter()
        .map(|w| w.radius())
        .chain(radii.iter().copied())
        .collect();
    let a_max = all.iter().copied().fold(0.0, f64::max);
    let a_move_max = radii.iter().copied().fold(0.0, f64::max);
    let r_fixed_max = fixed.iter().map(|w| w.radius()).fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| fixed[i].pos.y.total_cmp(&fixed[j].pos.y).then(i.cmp(&j)));
    let g = 1.0 + CONTACT_GAP;
    // Smallest radius still to come after disk k: the probe of "free room".
    let mut suffix_min = vec![f64::INFINITY; n + 1];
    for k in (0..n).rev() {
        suffix_min[k] = suffix_min[k + 1].min(radii[k]);
    }
    let mut st = Deposit {
        radii: &all,
        width,
        g,
        pos: Vec::with_capacity(m + n),
        // A cell of 2 a_max (1 + gap): contacts of a new disk lie within one
        // cell, pairs that a new disk can touch both of within two.
        grid: HashGrid::new(2.0 * a_max * g),
        active: Vec::new(),
        is_active: vec![false; m + n],
        scratch: Vec::new(),
    };
    for (j, w) in fixed.iter().enumerate() {
        st.pos.push(w.pos);
        st.grid.insert(j, w.pos);
    }
    let (mut next_fixed, mut top) = (0usize, 0.0f64);
    let mut around = Vec::new();
    for k in 0..n {
        let reach = top + 2.0 * (a_move_max + r_fixed_max) * g;
        while next_fixed < m && fixed[order[next_fixed]].pos.y <= reach {
            let j = order[next_fixed];
            if !st.covered(j, suffix_min[k], &mut around) {
                st.is_active[j] = true;
                st.active.push(j);
            }
            next_fixed += 1;
        }
        let site = st
            .lowest_site(radii[k])
            .ok_or(PackingError::NoSite { disk: k })?;
        let idx = m + k;
        st.pos.push(site);
        st.grid.insert(idx, site);
        st.is_active[idx] = true;
        st.active.push(idx);
        top = top.max(site.y + radii[k]);
        let probe = suffix_min[k + 1];
        if probe.is_finite() {
            st.bury_near(idx, probe);
        }
    }
    Ok(st.pos.split_off(m))
}

impl Deposit<'_> {
    /// The lowest stable non-overlapping site for a disk of radius `r`
    /// (ties: smallest x). One always exists: a disk dropped from above and
    /// rolled downhill ends at one, resting on supports with free room.
    fn lowest_site(&mut self, r: f64) -> Option<Vec2> {
        let mut best: Option<Vec2> = None;
        let mut near = std::mem::take(&mut self.scratch);
        let mut consider =
            |st: &Deposit, p: Vec2, s1: Support, s2: Support, near: &mut Vec<usize>| {
                let better = match best {
                    None => true,
                    Some(b) => p.y < b.y || (p.y == b.y && p.x < b.x),
                };
                if better && st.fits(p, r, near) && st.stable(p, s1, s2) {
                    best = Some(p);
                }
            };
        consider(
            self,
            Vec2::new(r, r),
            Support::Floor,
            Support::Left,
            &mut near,
        );
        consider(
            self,
            Vec2::new(self.width - r, r),
            Support::Floor,
            Support::Right,
            &mut near,
        );
        let mut partners = Vec::new();
        for idx in 0..self.active.len() {
            let i = self.active[idx];
            let (pi, big_r) = (self.pos[i], (self.radii[i] + r) * self.g);
            // Contact circle and the floor line y = r.
            let dy = r - pi.y;
            if dy.abs() <= big_r {
                let dx = (big_r * big_r - dy * dy).sqrt();
                for x in [pi.x - dx, pi.x + dx] {
                    consider(
                        self,
                        Vec2::new(x, r),
                        Support::Disk(i),
                        Support::Floor,
                        &mut near,
                    );
                }
            }
            // Contact circle and the wall lines x = r, x = L - r.
            for (x, wall) in [(r, Support::Left), (self.width - r, Support::Right)] {
                let dx = x - pi.x;
                if dx.abs() <= big_r {
                    let dy = (big_r * big_r - dx * dx).sqrt();
                    for y in [pi.y - dy, pi.y + dy] {
                        consider(self, Vec2::new(x, y), Support::Disk(i), wall, &mut near);
                    }
                }
            }
            // Contact circles of pairs of active disks.
            self.grid.near(pi, 2, &mut partners);
            for &j in &partners {
                if j <= i || !self.is_active[j] {
                    continue;
                }
                let (pj, rj) = (self.pos[j], (self.radii[j] + r) * self.g);
                let e = pj - pi;
                let dist = e.length();
                if dist == 0.0 || dist > big_r + rj || dist < (big_r - rj).abs() {
                    continue;
                }
                let along = (big_r * big_r - rj * rj + dist * dist) / (2.0 * dist);
                let h = (big_r * big_r - along * along).max(0.0).sqrt();
                let (u, perp) = (e / dist, Vec2::new(-e.y, e.x) / dist);
                for side in [-1.0, 1.0] {
                    let p = pi + along * u + side * h * perp;
                    consider(self, p, Support::Disk(i), Support::Disk(j), &mut near);
                }
            }
        }
        self.scratch = near;
        best
    }

    /// Whether a disk of radius `r` at `p` stays inside the pipe and clear of
    /// every placed disk (contacts at the construction distance allowed).
    fn fits(&self, p: Vec2, r: f64, near: &mut Vec<usize>) -> bool {
        if p.x < r * (1.0 - TOL) || p.x > self.width - r * (1.0 - TOL) || p.y < r * (1.0 - TOL) {
            return false;
        }
        self.grid.near(p, 1, near);
        near.iter().all(|&c| {
            let s = (r + self.radii[c]) * self.g;
            (p - self.pos[c]).length_squared() >= s * s * (1.0 - TOL)
        })
    }

    /// Whether a frictionless disk at `p` resting on `s1` and `s2` is held
    /// against gravity: `y_hat = l1 n1 + l2 n2` with `l1, l2 >= 0`.
    fn stable(&self, p: Vec2, s1: Support, s2: Support) -> bool {
        let normal = |s: Support| match s {
            Support::Disk(i) => (p - self.pos[i]).normalize(),
            Support::Left => Vec2::X,
            Support::Right => Vec2::NEG_X,
            Support::Floor => Vec2::Y,
        };
        let (n1, n2) = (normal(s1), normal(s2));
        if n1.y >= 1.0 - TOL || n2.y >= 1.0 - TOL {
            return true;
        }
        let cross = n1.perp_dot(n2);
        if cross.abs() < TOL {
            return false;
        }
        // Cramer's rule for l1 n1 + l2 n2 = (0, 1).
        let (l1, l2) = (-n2.x / cross, n1.x / cross);
        l1 >= -TOL && l2 >= -TOL
    }

    /// Re-examines the active disks a new disk `k` may have covered
    /// (including `k`), with the smallest radius still to come as the probe.
    fn bury_near(&mut self, k: usize, probe: f64) {
        let mut near = std::mem::take(&mut self.scratch);
        // A disk i is affected if k is within (a_i + a_k + 2 probe)(1 + gap)
        // <= 4 a_max (1 + gap) = two cells.
        self.grid.near(self.pos[k], 2, &mut near);
        let mut buried = false;
        let mut around = Vec::new();
        for &i in &near {
            if self.is_active[i] && self.covered(i, probe, &mut around) {
                self.is_active[i] = false;
                buried = true;
            }
        }
        self.scratch = near;
        if buried {
            let is_active = &self.is_active;
            self.active.retain(|&i| is_active[i]);
        }
    }

    /// Whether the contact circle of disk `i` for a disk of radius `r` is
    /// entirely blocked by its neighbours and the walls. The blocked arcs are
    /// open, so arcs that only touch leave a free point of zero width: that
    /// point is counted as covered, as it holds a disk only in exact
    /// arithmetic.
    fn covered(&self, i: usize, r: f64, around: &mut Vec<usize>) -> bool {
        let (pi, big_r) = (self.pos[i], (self.radii[i] + r) * self.g);
        let mut arcs: Vec<(f64, f64)> = Vec::new();
        // A point p_i + R (cos t, sin t) is blocked by disk j when
        // cos(t - phi) > c = (R^2 + D^2 - S^2) / (2 R D) (law of cosines).
        self.grid.near(pi, 2, around);
        for &j in around.iter() {
            if j == i {
                continue;
            }
            let e = self.pos[j] - pi;
            let dist = e.length();
            let s = (self.radii[j] + r) * self.g;
            let c = (big_r * big_r + dist * dist - s * s) / (2.0 * big_r * dist);
            if c < 1.0 {
                let half = c.max(-1.0).acos();
                let phi = e.y.atan2(e.x);
                arcs.push((phi - half, phi + half));
            }
        }
        // Walls and floor: x >= r, x <= L - r, y >= r on the circle.
        let c_left = (r - pi.x) / big_r; // blocked where cos t < c_left
        if c_left > -1.0 {
            let half = PI - c_left.min(1.0).acos();
            arcs.push((PI - half, PI + half));
        }
        let c_right = (self.width - r - pi.x) / big_r; // blocked where cos t > c_right
        if c_right < 1.0 {
            let half = c_right.max(-1.0).acos();
            arcs.push((-half, half));
        }
        let c_floor = (r - pi.y) / big_r; // blocked where sin t < c_floor
        if c_floor > -1.0 {
            let half = (-c_floor).min(1.0).acos();
            arcs.push((-0.5 * PI - half, -0.5 * PI + half));
        }
        circle_covered(&arcs)
    }
}

/// Whether open arcs `(lo, hi)` (radians, `hi - lo` their length) cover the
/// whole circle, counting gaps of zero width as covered.
pub(super) fn circle_covered(arcs: &[(f64, f64)]) -> bool {
    let mut pieces: Vec<(f64, f64)> = Vec::with_capacity(arcs.len() + 2);
    for &(lo, hi) in arcs.iter() {
        if hi - lo >= TAU {
            return true;
        }
        let start = lo.rem_euclid(TAU);
        let end = start + (hi - lo);
        if end > TAU {
            pieces.push((start, TAU));
            pieces.push((0.0, end - TAU));
        } else {
            pieces.push((start, end));
        }
    }
    pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut reach = 0.0;
    for (lo, hi) in pieces {
        if lo > reach {
            return false;
        }
        reach = f64::max(reach, hi);
    }
    reach >= TAU
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_covering_the_circle() {
        // Two half circles that overlap cover it; one that leaves a gap of
        // 0.1 rad does not; an arc wrapping through zero is split correctly.
        assert!(circle_covered(&[(-0.1, PI + 0.1), (PI, TAU)]));
        assert!(!circle_covered(&[(0.0, PI), (PI + 0.1, TAU)]));
        assert!(circle_covered(&[(-1.0, 1.0), (0.5, TAU - 0.5)]));
        assert!(!circle_covered(&[(-1.0, 1.0), (1.5, TAU - 1.5)]));
    }

    #[test]
    fn stability_cone() {
        let st = Deposit {
            radii: &[0.5, 0.5],
            width: 10.0,
            g: 1.0,
            pos: vec![Vec2::new(1.0, 0.5), Vec2::new(2.0, 0.5)],
            grid: HashGrid::new(1.0),
            active: vec![],
            is_active: vec![],
            scratch: vec![],
        };
        let pocket = Vec2::new(1.5, 0.5 + 0.75f64.sqrt());
        assert!(st.stable(pocket, Support::Disk(0), Support::Disk(1)));
        // Leaning on disk 1 from the right: a wall to its right holds it, a
        // wall to its left (pushing it off, to the right) does not.
        let right = Vec2::new(2.0 + 0.75f64.sqrt(), 1.0);
        assert!(st.stable(right, Support::Disk(1), Support::Right));
        assert!(!st.stable(right, Support::Disk(1), Support::Left));
        // Against the left wall on top of disk 0, to its left: held.
        let wall = Vec2::new(0.5, 0.5 + 0.75f64.sqrt());
        assert!(st.stable(wall, Support::Disk(0), Support::Left));
    }
}
