//! Step 3 of a polydisperse pipe packing: lift and drop. The lift clears the
//! relaxation's last overlaps exactly, the drop closes the gaps left by
//! disks that sprang off their contacts, so every disk rests on something
//! (the module header of `crate::packing`).

use super::{CONTACT_GAP, TOL};
use crate::error::PackingError;
use crate::grid::HashGrid;
use crate::{Vec2, WallDisk};

/// The relative overshoot of [`lift`]'s moves from its third pass over a
/// disk on: 1e-7 of a contact distance, a tenth of a nanometre for
/// millimetre disks.
const LIFT_OVERSHOOT: f64 = 1e-7;

/// The most passes [`lift`] makes over one disk before it gives up.
const LIFT_MAX_PASSES: usize = 10_000;

/// Clears the last overlaps of the relaxation: disks, in order of height
/// (ties: x, then index), are pulled inside the walls, pushed straight away
/// from the wall line (along x, into the pipe) out of any wall disk of
/// `fixed` they overlap, and lifted straight up to the lowest height where
/// they clear every disk already done, at the construction distance
/// `(a_i + a_j)(1 + CONTACT_GAP)`; pushes and lifts alternate until the disk
/// overlaps nothing. A push away from the wall only moves a disk farther
/// from every wall disk of that wall (their centres lie on or behind the
/// wall line). Returns the largest displacement, m.
pub(super) fn lift(
    radii: &[f64],
    pos: &mut [Vec2],
    width: f64,
    fixed: &[WallDisk],
) -> Result<f64, PackingError> {
    let g = 1.0 + CONTACT_GAP;
    let a_max = radii
        .iter()
        .copied()
        .chain(fixed.iter().map(|w| w.radius()))
        .fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by(|&i, &j| {
        pos[i]
            .y
            .total_cmp(&pos[j].y)
            .then(pos[i].x.total_cmp(&pos[j].x))
            .then(i.cmp(&j))
    });
    let cell = 2.0 * a_max * g;
    let mut grid = HashGrid::new(cell);
    let mut walls = HashGrid::new(cell);
    for (k, w) in fixed.iter().enumerate() {
        walls.insert(k, w.pos);
    }
    let mut near = Vec::new();
    let mut max_move = 0.0f64;
    // Against rough walls the disk-disk test admits what [`project`]
    // leaves (round-off, TOL relative in the squared distance, far below
    // the contact gap); for flat walls it is exact.
    let tol = if fixed.is_empty() { 0.0 } else { TOL };
    for &i in &order {
        let a = radii[i];
        let mut p = Vec2::new(pos[i].x.clamp(a, width - a), pos[i].y.max(a));
        if !fixed.is_empty() {
            // Against wall disks, first the nearest free place (module
            // docs): plain pushes and lifts would make a disk wedged
            // between a wall disk above and a disk below climb over the
            // latter.
            let mut obstacles: Vec<(Vec2, f64)> = Vec::new();
            walls.near(p, 1, &mut near);
            obstacles.extend(
                near.iter()
                    .map(|&k| (fixed[k].pos, (a + fixed[k].radius()) * g)),
            );
            grid.near(p, 1, &mut near);
            obstacles.extend(near.iter().map(|&j| (pos[j], (a + radii[j]) * g)));
            p = project(p, a, width, &obstacles);
        }
        // Each pass pushes p out of the wall disks it overlaps, then raises
        // it above every disk it overlaps; the next pass looks again from
        // the new place, until nothing moves.
        let mut passes = 0;
        loop {
            // A disk wedged between a wall disk and a disk below would
            // approach the wedge point only asymptotically by alternating
            // exact moves; from the third pass on each move overshoots by
            // LIFT_OVERSHOOT of the contact distance, which ends it.
            let g = if passes >= 2 { g + LIFT_OVERSHOOT } else { g };
            let mut pushed = false;
            walls.near(p, 1, &mut near);
            for &k in &near {
                let (q, s) = (fixed[k].pos, (a + fixed[k].radius()) * g);
                let d = p - q;
                // TOL: the push cannot resolve an overlap below the
                // round-off of x (1e-16 relative to the pipe's width), and
                // the contact gap, 1e-9, keeps what remains a gap.
                if d.length_squared() < s * s * (1.0 - TOL) {
                    let dx = (s * s - d.y * d.y).max(0.0).sqrt();
                    p.x = if q.x < 0.5 * width {
                        p.x.max(q.x + dx)
                    } else {
                        p.x.min(q.x - dx)
                    };
                    pushed = true;
                }
            }
            grid.near(p, 1, &mut near);
            let mut y = p.y;
            for &j in &near {
                let s = (a + radii[j]) * g;
                let d = p - pos[j];
                if d.length_squared() < s * s * (1.0 - tol) {
                    y = y.max(pos[j].y + (s * s - d.x * d.x).max(0.0).sqrt());
                }
            }
            if y == p.y && !pushed {
                break;
            }
            p.y = y;
            passes += 1;
            if passes > LIFT_MAX_PASSES || !p.is_finite() {
                return Err(PackingError::Stuck {
                    disk: i,
                    passes: LIFT_MAX_PASSES,
                });
            }
        }
        max_move = max_move.max((p - pos[i]).length());
        pos[i] = p;
        grid.insert(i, p);
    }
    Ok(max_move)
}

/// The most passes of [`project`].
const PROJECT_PASSES: usize = 200;

/// Moves a disk of radius `a` at `p` to a nearby place clear of the
/// `obstacles` (centre, contact distance) and inside the pipe of width
/// `width` above the floor, by repeated projections: out of each obstacle
/// it overlaps, along the line of centres, to contact; into the pipe. For
/// overlaps as small as the relaxation leaves (1e-4 of a contact distance)
/// this converges to the nearest free point; from the third pass on the
/// projections overshoot by [`LIFT_OVERSHOOT`] so a wedge ends in a finite
/// number of passes. After [`PROJECT_PASSES`] it returns what it has (the
/// caller clears what is left).
fn project(mut p: Vec2, a: f64, width: f64, obstacles: &[(Vec2, f64)]) -> Vec2 {
    for pass in 0..PROJECT_PASSES {
        let extra = if pass >= 2 { 1.0 + LIFT_OVERSHOOT } else { 1.0 };
        let mut moved = false;
        for &(q, s) in obstacles {
            let s = s * extra;
            let d = p - q;
            let r2 = d.length_squared();
            if r2 < s * s * (1.0 - TOL) && r2 > 0.0 {
                p = q + d * (s / r2.sqrt());
                moved = true;
            }
        }
        let c = Vec2::new(p.x.clamp(a, width - a), p.y.max(a));
        if c != p {
            p = c;
            moved = true;
        }
        if !moved {
            break;
        }
    }
    p
}

/// Lets every disk down onto what is below it: disks in order of height
/// (ties: x, then index) drop straight down until they touch, at the
/// construction distance, the floor, a wall disk of `fixed` or a disk
/// already done. Undoes the small gaps that unloading (disks springing up
/// off their contacts) and the lift leave, so every disk rests on
/// something. Moving down only increases the distance to the disks not yet
/// done (they are higher) and to the wall disks above, and stops at the
/// first contact with one done or a wall disk below, so nothing comes to
/// overlap. Returns the largest drop, m.
pub(super) fn drop_down(radii: &[f64], pos: &mut [Vec2], fixed: &[WallDisk]) -> f64 {
    let g = 1.0 + CONTACT_GAP;
    let n = pos.len();
    let a_max = radii
        .iter()
        .copied()
        .chain(fixed.iter().map(|w| w.radius()))
        .fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        pos[i]
            .y
            .total_cmp(&pos[j].y)
            .then(pos[i].x.total_cmp(&pos[j].x))
            .then(i.cmp(&j))
    });
    let mut grid = HashGrid::new(2.0 * a_max * g);
    // Wall disks carry the indices n.. in the grid.
    for (k, w) in fixed.iter().enumerate() {
        grid.insert(n + k, w.pos);
    }
    let mut near = Vec::new();
    let mut max_drop = 0.0f64;
    for &i in &order {
        let a = radii[i];
        let mut p = pos[i];
        // Two cells around p hold every disk done that can stop a drop of up
        // to one cell (a stopper sits at most a contact distance <= one cell
        // below its contact height). If the drop is longer, go down a cell
        // (nothing is in the way there) and look again.
        loop {
            grid.near(p, 2, &mut near);
            let mut stop = a;
            for &j in &near {
                let (q, rj) = if j < n {
                    (pos[j], radii[j])
                } else {
                    (fixed[j - n].pos, fixed[j - n].radius())
                };
                let s = (a + rj) * g;
                let dx = p.x - q.x;
                if dx.abs() < s && q.y <= p.y {
                    stop = stop.max(q.y + (s * s - dx * dx).sqrt());
                }
            }
            let stop = stop.min(p.y);
            if stop >= p.y - grid.cell() {
                p.y = stop;
                break;
            }
            p.y -= grid.cell();
        }
        max_drop = max_drop.max(pos[i].y - p.y);
        pos[i] = p;
        grid.insert(i, p);
    }
    max_drop
}
