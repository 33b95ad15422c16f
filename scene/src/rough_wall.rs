//! Rough side walls: a row of immobile wall disks ([`WallDisk`]) along each
//! vertical side wall of a pipe, the seed paper's open problem of "rough
//! walls" (docs/model.md section 3: walls made of fixed disks).
//!
//! Geometry of a row along a vertical wall at `x = x_w` with inward normal
//! `n = +-x_hat`:
//!
//! - centres at `x = x_w - recess n_x` (on the wall line for `recess = 0`,
//!   the default; a positive recess sets them behind it, so they stick out
//!   of the flat wall by `r - recess` only),
//! - heights `y_k = y_start + k spacing`, `k = 0, 1, ...`, up to the first
//!   centre at or above `y_end`, so the row covers `[y_start, y_end]`,
//! - diameters uniform in `[diameter - w, diameter + w]` (`w = 0`:
//!   monodisperse), drawn in order of `k` from a `Pcg64` with state `seed`
//!   and stream the wall's index, so the two walls of a pipe get different
//!   rows and a row built to a larger `y_end` starts with the same disks
//!   (the packing relies on that: it builds the row to the pile's height
//!   first and to the domain's top last).
//!
//! Wall disks of one row may overlap each other (a spacing below the
//! diameter); the flat wall stays behind the row, so a disk small enough to
//! slip between two wall disks meets the flat wall.
//!
//! How close a disk of radius `a` can come to the flat wall
//! ([`closest_approach`]): the domain-side boundary of the union of the
//! exclusion circles (radius `r_k + a` around each wall disk) is made of
//! arcs facing into the domain, whose distance from the wall is smallest at
//! their end points, the intersections of two circles. The smallest
//! distance of any such intersection (or `a`, if two neighbouring circles
//! leave a gap the disk fits through, or if a pocket is deeper than the
//! flat wall) bounds from below the distance of every disk centre that
//! overlaps no wall disk and lies in front of the row.

use crate::error::PackingError;
use crate::{Scene, Vec2, Wall, WallDisk, WallRole};
use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// The largest number of wall disks one row may have.
pub const MAX_ROW_DISKS: usize = 1_000_000;

/// How the side walls of a pipe are lined with wall disks. Default: disks
/// of 1 mm on 1 mm centres (a row of touching disks), monodisperse, centres
/// on the wall line, seed 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoughWall {
    /// Mean diameter of the wall disks, m, finite and positive. Default 1e-3.
    pub diameter_m: f64,
    /// Centre spacing along the wall, m, finite, positive and at most 100
    /// diameters. Default 1e-3 (touching, for monodisperse wall disks).
    pub spacing_m: f64,
    /// Half-width of the uniform diameter distribution
    /// `[diameter - w, diameter + w]`, m, `0 <= w < diameter / 2`.
    /// Default 0 (monodisperse).
    pub w_m: f64,
    /// How far behind the wall line the centres sit, m,
    /// `0 <= recess < (diameter - w) / 2` (every wall disk still sticks out
    /// of the flat wall). Default 0 (centres on the line).
    pub recess_m: f64,
    /// Seed of the diameters (only used when `w_m > 0`). Default 1.
    pub seed: u64,
}

impl Default for RoughWall {
    fn default() -> Self {
        Self {
            diameter_m: 1e-3,
            spacing_m: 1e-3,
            w_m: 0.0,
            recess_m: 0.0,
            seed: 1,
        }
    }
}

fn param(key: &'static str, value: impl ToString, expected: impl Into<String>) -> PackingError {
    PackingError::Param {
        key,
        value: value.to_string(),
        expected: expected.into(),
    }
}

impl RoughWall {
    /// Checks every parameter and returns the first one out of range, naming
    /// the key (`rough.diameter_m`, ...), the value and the allowed range.
    pub fn validate(&self) -> Result<(), PackingError> {
        let d = self.diameter_m;
        if !(d.is_finite() && d > 0.0) {
            return Err(param("rough.diameter_m", d, "a finite diameter_m > 0"));
        }
        if !(self.w_m.is_finite() && self.w_m >= 0.0 && self.w_m < 0.5 * d) {
            return Err(param(
                "rough.w_m",
                self.w_m,
                format!("0 <= w_m < diameter_m / 2 = {}", 0.5 * d),
            ));
        }
        if !(self.spacing_m.is_finite() && self.spacing_m > 0.0 && self.spacing_m <= 100.0 * d) {
            return Err(param(
                "rough.spacing_m",
                self.spacing_m,
                format!("0 < spacing_m <= 100 diameter_m = {}", 100.0 * d),
            ));
        }
        let r_min = 0.5 * (d - self.w_m);
        if !(self.recess_m.is_finite() && self.recess_m >= 0.0 && self.recess_m < r_min) {
            return Err(param(
                "rough.recess_m",
                self.recess_m,
                format!("0 <= recess_m < (diameter_m - w_m) / 2 = {r_min}"),
            ));
        }
        Ok(())
    }

    /// Largest wall-disk radius, m.
    pub fn max_radius(&self) -> f64 {
        0.5 * (self.diameter_m + self.w_m)
    }

    /// The row lining the vertical wall `wall` (index `wall_index` in its
    /// scene), centres from `y_start` up to the first at or above `y_end`
    /// (module docs). Refuses a wall that is not vertical, bad parameters,
    /// `y_end < y_start`, and rows of more than [`MAX_ROW_DISKS`].
    pub fn row(
        &self,
        wall: &Wall,
        wall_index: usize,
        y_start: f64,
        y_end: f64,
    ) -> Result<Vec<WallDisk>, PackingError> {
        self.validate()?;
        let n = wall.normal();
        if n.y.abs() > 1e-12 || !n.x.is_finite() {
            return Err(param(
                "rough wall",
                format!("wall '{}' with normal ({}, {})", wall.name, n.x, n.y),
                "a vertical wall (normal along x)",
            ));
        }
        if !(y_start.is_finite() && y_end.is_finite() && y_end >= y_start) {
            return Err(param(
                "rough wall height",
                format!("[{y_start}, {y_end}]"),
                "finite y_start <= y_end",
            ));
        }
        let count = ((y_end - y_start) / self.spacing_m).ceil() + 1.0;
        if count > MAX_ROW_DISKS as f64 {
            return Err(param(
                "rough.spacing_m",
                self.spacing_m,
                format!(
                    "at most {MAX_ROW_DISKS} wall disks per row over {} m",
                    y_end - y_start
                ),
            ));
        }
        let x = wall.point().x - self.recess_m * n.x.signum();
        let mut rng = Pcg64::new(u128::from(self.seed), wall_index as u128);
        Ok((0..count as usize)
            .map(|k| {
                let diameter = if self.w_m > 0.0 {
                    self.diameter_m - self.w_m + 2.0 * self.w_m * rng.random::<f64>()
                } else {
                    self.diameter_m
                };
                let y = y_start + k as f64 * self.spacing_m;
                WallDisk::new(Vec2::new(x, y), 0.5 * diameter, wall_index)
            })
            .collect())
    }

    /// Lines every side wall (role [`WallRole::Side`]) of `scene` with a row
    /// from `y_start` to `y_end` and returns the number of wall disks added.
    pub fn line_side_walls(
        &self,
        scene: &mut Scene,
        y_start: f64,
        y_end: f64,
    ) -> Result<usize, PackingError> {
        let mut added = 0;
        for k in 0..scene.walls.len() {
            if scene.walls[k].role != WallRole::Side {
                continue;
            }
            let row = self.row(&scene.walls[k], k, y_start, y_end)?;
            added += row.len();
            scene.wall_disks.extend(row);
        }
        Ok(added)
    }
}

/// The smallest distance from the line of `wall` at which the centre of a
/// disk of radius `a` can sit in front of the wall disks of `row` (those of
/// the row lining that wall) without overlapping any of them, m: a lower
/// bound, exact for a row of equal disks (module docs). The row is taken in
/// order of height; pairs up to three apart are intersected, which covers
/// every pocket of a row whose diameters vary by less than a factor 3.
/// Gives `a` (the flat wall) when the disk fits between two neighbours or
/// when the row has fewer than two disks.
pub fn closest_approach(row: &[WallDisk], wall: &Wall, a: f64) -> f64 {
    let mut disks: Vec<&WallDisk> = row.iter().collect();
    disks.sort_by(|p, q| p.pos.y.total_cmp(&q.pos.y));
    let mut best = f64::INFINITY;
    for i in 0..disks.len() {
        for j in i + 1..(i + 4).min(disks.len()) {
            let (p, q) = (disks[i], disks[j]);
            let (ri, rj) = (p.radius() + a, q.radius() + a);
            let e = q.pos - p.pos;
            let dist = e.length();
            if dist == 0.0 {
                continue;
            }
            if dist > ri + rj {
                if j == i + 1 {
                    return a;
                }
                continue;
            }
            let along = (ri * ri - rj * rj + dist * dist) / (2.0 * dist);
            let h = (ri * ri - along * along).max(0.0).sqrt();
            let (u, perp) = (e / dist, Vec2::new(-e.y, e.x) / dist);
            for side in [-1.0, 1.0] {
                let c = p.pos + along * u + side * h * perp;
                let d = wall.distance(c);
                // Only the free intersections (inside no other exclusion
                // circle, up to round-off) are vertices of the envelope.
                let lo = i.saturating_sub(3);
                let hi = (j + 4).min(disks.len());
                let free = (lo..hi).filter(|&k| k != i && k != j).all(|k| {
                    let s = disks[k].radius() + a;
                    (c - disks[k].pos).length_squared() >= s * s * (1.0 - 1e-12)
                });
                if free && d > wall.distance(p.pos) {
                    best = best.min(d);
                }
            }
        }
    }
    if best.is_finite() {
        best.max(a)
    } else {
        a
    }
}
