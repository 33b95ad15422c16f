//! Packing fraction along the pipe height.
//!
//! The pipe is cut into horizontal slices `[y_k, y_k + dy)` of width `L`
//! (the distance between the side walls). The packing (area) fraction of a
//! slice is the disk area inside it divided by `L dy`. The area of a disk of
//! radius `a` centred at height `y_c` below the line `y` is the circular
//! segment area
//!
//! `F(u) = a^2 (u sqrt(1 - u^2) + asin(u) + pi / 2)`, `u = clamp((y - y_c) / a, -1, 1)`,
//!
//! so a disk contributes exactly `F(u_1) - F(u_0)` to the slice `[y_0, y_1)`
//! and the fractions of all slices add up to the total disk area over
//! `L dy`, whatever the slice width. Disks are inside the walls, so no
//! clipping in x is needed. The paper's initial packing fraction is about
//! 0.84 in the dense part (docs/model.md section 5).

use super::Pipe;
use scene::Snapshot;
use std::f64::consts::FRAC_PI_2;

/// Horizontal slices of the pipe: `n` slices of height `dy` from `y0` up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slices {
    /// Bottom of the lowest slice, m.
    pub y0: f64,
    /// Slice height, m.
    pub dy: f64,
    /// Number of slices.
    pub n: usize,
}

impl Slices {
    /// Centre height of slice `k`, m.
    pub fn centre(&self, k: usize) -> f64 {
        self.y0 + (k as f64 + 0.5) * self.dy
    }

    /// Top of the highest slice, m.
    pub fn top(&self) -> f64 {
        self.y0 + self.n as f64 * self.dy
    }
}

/// Area of a disk of radius `a` centred at height `yc` that lies below the
/// horizontal line `y`, m^2.
pub fn area_below(yc: f64, a: f64, y: f64) -> f64 {
    let u = ((y - yc) / a).clamp(-1.0, 1.0);
    a * a * (u * (1.0 - u * u).sqrt() + u.asin() + FRAC_PI_2)
}

/// Packing fraction of each slice.
pub fn packing_profile(snap: &Snapshot, pipe: &Pipe, slices: &Slices) -> Vec<f64> {
    let mut area = vec![0.0; slices.n];
    for (p, &a) in snap.pos.iter().zip(&snap.radius) {
        let lo = ((p.y - a - slices.y0) / slices.dy).floor();
        let hi = ((p.y + a - slices.y0) / slices.dy).floor();
        if hi < 0.0 || lo >= slices.n as f64 {
            continue;
        }
        let lo = lo.max(0.0) as usize;
        let hi = (hi as usize).min(slices.n - 1);
        for (k, cell) in area.iter_mut().enumerate().take(hi + 1).skip(lo) {
            let y_a = slices.y0 + k as f64 * slices.dy;
            *cell += area_below(p.y, a, y_a + slices.dy) - area_below(p.y, a, y_a);
        }
    }
    let slice_area = pipe.width() * slices.dy;
    area.into_iter().map(|s| s / slice_area).collect()
}

/// Packing fraction of the band `[y_a, y_b)` (one slice of any height).
pub fn packing_fraction_between(snap: &Snapshot, pipe: &Pipe, y_a: f64, y_b: f64) -> f64 {
    let s = Slices {
        y0: y_a,
        dy: y_b - y_a,
        n: 1,
    };
    packing_profile(snap, pipe, &s)[0]
}

/// Packing fraction of the *core* of a pile: the band between the 10th and
/// the 90th percentile of the disk centre heights (sorted heights, index
/// `floor(q (n - 1))`). It follows the dilution of the pile and ignores the
/// few loose disks above and below it. `NaN` for fewer than two disks or a
/// band of zero height.
pub fn core_fraction(snap: &Snapshot, pipe: &Pipe) -> f64 {
    let mut y: Vec<f64> = snap.pos.iter().map(|p| p.y).collect();
    if y.len() < 2 {
        return f64::NAN;
    }
    y.sort_by(f64::total_cmp);
    let q = |f: f64| y[(f * (y.len() - 1) as f64).floor() as usize];
    let (lo, hi) = (q(0.1), q(0.9));
    if hi > lo {
        packing_fraction_between(snap, pipe, lo, hi)
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use scene::Vec2;
    use std::f64::consts::PI;

    fn snapshot(pos: Vec<Vec2>, a: f64) -> Snapshot {
        let n = pos.len();
        Snapshot {
            time: 0.0,
            id: (0..n).collect(),
            vel: vec![Vec2::ZERO; n],
            spin: vec![0.0; n],
            radius: vec![a; n],
            mass: vec![1.0; n],
            pos,
        }
    }

    #[test]
    fn segment_area_limits() {
        // Below the bottom: nothing; above the top: the whole disk; through
        // the centre: half of it.
        assert_eq!(area_below(0.0, 1.0, -2.0), 0.0);
        assert_relative_eq!(area_below(0.0, 1.0, 2.0), PI, epsilon = 1e-15);
        assert_relative_eq!(area_below(0.0, 1.0, 0.0), PI / 2.0, epsilon = 1e-15);
    }

    #[test]
    fn square_lattice_gives_pi_over_4() {
        // 10 columns x 20 rows of disks of radius a on a square lattice of
        // spacing 2a filling a pipe of width 20a: every slice whose height
        // is a whole number of rows holds pi/4 of its area in disks, at any
        // offset. Round-off of the segment formula is ~1e-15 per disk.
        let a = 0.5e-3;
        let pipe = Pipe::new(0.0, 20.0 * a);
        let mut pos = Vec::new();
        for r in 0..20 {
            for c in 0..10 {
                pos.push(Vec2::new((2 * c + 1) as f64 * a, (2 * r + 1) as f64 * a));
            }
        }
        let snap = snapshot(pos, a);
        for offset in [0.0, 0.3 * a, 1.1 * a] {
            let s = Slices {
                y0: 4.0 * a + offset,
                dy: 2.0 * a,
                n: 15,
            };
            for phi in packing_profile(&snap, &pipe, &s) {
                assert_relative_eq!(phi, PI / 4.0, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn core_of_a_square_lattice_is_pi_over_4() {
        // 10 x 21 disks: the 10th and 90th percentiles of the centre heights
        // are row centres, a whole number of rows apart, so the band holds
        // exactly pi/4 (see the test above); loose disks far above and below
        // do not move the percentiles by more than a row.
        let a = 0.5e-3;
        let pipe = Pipe::new(0.0, 20.0 * a);
        let mut pos = Vec::new();
        for r in 0..21 {
            for c in 0..10 {
                pos.push(Vec2::new((2 * c + 1) as f64 * a, (2 * r + 1) as f64 * a));
            }
        }
        let snap = snapshot(pos.clone(), a);
        assert_relative_eq!(core_fraction(&snap, &pipe), PI / 4.0, max_relative = 1e-12);
        pos.push(Vec2::new(5.0 * a, 200.0 * a));
        pos.push(Vec2::new(5.0 * a, -200.0 * a));
        assert_relative_eq!(
            core_fraction(&snapshot(pos, a), &pipe),
            PI / 4.0,
            max_relative = 1e-12
        );
        assert!(core_fraction(&snapshot(vec![Vec2::ZERO], a), &pipe).is_nan());
    }

    #[test]
    fn triangular_lattice_gives_its_density() {
        // Rows of 10 touching disks, alternate rows shifted by a, row
        // spacing sqrt(3) a: the densest packing, pi / (2 sqrt 3) = 0.9069,
        // in a slice of exactly two rows. The pipe is 21a wide so the shifted
        // rows fit; the fraction is then scaled by 20/21 (the empty half
        // disk width at the end of each row).
        let a = 0.5e-3;
        let h = 3f64.sqrt() * a;
        let pipe = Pipe::new(0.0, 21.0 * a);
        let mut pos = Vec::new();
        for r in 0..30 {
            let shift = if r % 2 == 0 { 0.0 } else { a };
            for c in 0..10 {
                pos.push(Vec2::new((2 * c + 1) as f64 * a + shift, a + r as f64 * h));
            }
        }
        let snap = snapshot(pos, a);
        let phi = packing_fraction_between(&snap, &pipe, a + 5.0 * h, a + 25.0 * h);
        assert_relative_eq!(
            phi,
            PI / (2.0 * 3f64.sqrt()) * 20.0 / 21.0,
            max_relative = 1e-12
        );
    }

    #[test]
    fn slices_add_up_to_total_area() {
        // Whatever the slicing, the fractions sum to the disk area over
        // L dy when all disks are inside the slices.
        let a = 0.4e-3;
        let pipe = Pipe::new(0.0, 5e-3);
        let snap = snapshot(
            vec![
                Vec2::new(1e-3, 1.234e-3),
                Vec2::new(3e-3, 2.71e-3),
                Vec2::new(2e-3, 0.5e-3),
            ],
            a,
        );
        let s = Slices {
            y0: 0.0,
            dy: 0.37e-3,
            n: 12,
        };
        let sum: f64 = packing_profile(&snap, &pipe, &s).iter().sum();
        assert_relative_eq!(
            sum * pipe.width() * s.dy,
            3.0 * PI * a * a,
            max_relative = 1e-12
        );
    }
}
