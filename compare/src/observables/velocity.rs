//! Vertical velocity across the pipe width, and the centre of mass against
//! free fall.
//!
//! - Profile: the pipe width `L` is cut into `n` vertical columns of equal
//!   width; each disk belongs to the column holding its centre; the column's
//!   velocity is the mass-weighted mean `sum m v_y / sum m` of its disks.
//! - Layers: the *wall layer* holds the disks whose centre lies less than
//!   `layer` (default one mean diameter `d0`) from the nearer wall line, so
//!   it is the first layer of particles touching a wall; the *centre layer*
//!   holds the disks whose centre lies less than `layer` from the pipe axis.
//!   The seed paper finds mass flow in the centre and less downward
//!   acceleration near the walls, with the pipe breaking along the line one
//!   diameter from the wall (docs/model.md section 5); this measures it.
//! - Centre of mass: `y_cm = sum m y / sum m`, `v_cm` alike. Free fall of the
//!   same mass from the same start is `y_cm(0) + v_cm(0) t + g_y t^2 / 2`; the
//!   lag behind it is the integrated effect of the wall friction.
//! - Shear line: in each half of the pipe, the column boundary across which
//!   the mean vertical velocity jumps most (the outer column moving up
//!   relative to the inner one) is where the packing breaks; its distance
//!   from the wall is reported.

use super::Pipe;
use scene::Snapshot;

/// Mean vertical velocity per column: `(x of column centre, mass-weighted
/// mean v_y, number of disks)`; `v_y` is NaN for an empty column.
pub fn velocity_profile(snap: &Snapshot, pipe: &Pipe, n: usize) -> Vec<(f64, f64, usize)> {
    let w = pipe.width() / n as f64;
    let mut m = vec![0.0; n];
    let mut p = vec![0.0; n];
    let mut c = vec![0usize; n];
    for k in 0..snap.len() {
        let col = (((snap.pos[k].x - pipe.x_left) / w).floor().max(0.0) as usize).min(n - 1);
        m[col] += snap.mass[k];
        p[col] += snap.mass[k] * snap.vel[k].y;
        c[col] += 1;
    }
    (0..n)
        .map(|k| {
            let x = pipe.x_left + (k as f64 + 0.5) * w;
            let v = if c[k] > 0 { p[k] / m[k] } else { f64::NAN };
            (x, v, c[k])
        })
        .collect()
}

/// Mass-weighted mean vertical velocity of the wall layer and of the centre
/// layer (see the module docs), NaN where the layer is empty.
pub fn layer_velocities(snap: &Snapshot, pipe: &Pipe, layer: f64) -> (f64, f64) {
    let (mut mw, mut pw, mut mc, mut pc) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..snap.len() {
        let x = snap.pos[k].x;
        let (m, vy) = (snap.mass[k], snap.vel[k].y);
        if pipe.wall_distance(x) < layer {
            mw += m;
            pw += m * vy;
        }
        if (x - pipe.centre()).abs() < layer {
            mc += m;
            pc += m * vy;
        }
    }
    let mean = |p: f64, m: f64| if m > 0.0 { p / m } else { f64::NAN };
    (mean(pw, mw), mean(pc, mc))
}

/// Centre of mass height and vertical velocity `(y_cm, v_cm)`; NaN for an
/// empty snapshot.
pub fn centre_of_mass(snap: &Snapshot) -> (f64, f64) {
    let (mut m, mut my, mut mv) = (0.0, 0.0, 0.0);
    for k in 0..snap.len() {
        m += snap.mass[k];
        my += snap.mass[k] * snap.pos[k].y;
        mv += snap.mass[k] * snap.vel[k].y;
    }
    if m > 0.0 {
        (my / m, mv / m)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// Free fall from `(y0, v0)` after time `t` under vertical gravity `g_y`
/// (negative downwards): `(y, v)`.
pub fn free_fall(y0: f64, v0: f64, g_y: f64, t: f64) -> (f64, f64) {
    (y0 + v0 * t + 0.5 * g_y * t * t, v0 + g_y * t)
}

/// A shear line: where, and by how much, the velocity jumps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearLine {
    /// Distance of the column boundary from the wall, m.
    pub from_wall: f64,
    /// The jump: outer column's mean `v_y` minus inner column's, m/s
    /// (positive: the inner one falls faster).
    pub jump: f64,
}

/// The shear line in the left and in the right half of a velocity profile
/// (from [`velocity_profile`], an even number of columns): the column
/// boundary, counted from each wall towards the axis, across which the inner
/// column moves down fastest relative to the outer one. `None` for a half
/// with an empty column or fewer than two columns. In a plug flow every jump
/// is noise, so read `from_wall` together with `jump`.
pub fn shear_lines(
    profile: &[(f64, f64, usize)],
    pipe: &Pipe,
) -> (Option<ShearLine>, Option<ShearLine>) {
    let n = profile.len();
    let half = n / 2;
    let w = pipe.width() / n as f64;
    let best = |cols: &[f64]| -> Option<ShearLine> {
        if cols.len() < 2 || cols.iter().any(|v| !v.is_finite()) {
            return None;
        }
        // cols[0] is at the wall; boundary k sits k+1 column widths in.
        let mut best_k = 0;
        let mut best_jump = f64::NEG_INFINITY;
        for k in 0..cols.len() - 1 {
            let jump = cols[k] - cols[k + 1];
            if jump > best_jump {
                best_jump = jump;
                best_k = k;
            }
        }
        Some(ShearLine {
            from_wall: (best_k + 1) as f64 * w,
            jump: best_jump,
        })
    };
    let left: Vec<f64> = profile[..half].iter().map(|c| c.1).collect();
    let right: Vec<f64> = profile[n - half..].iter().rev().map(|c| c.1).collect();
    (best(&left), best(&right))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use scene::Vec2;

    /// Disks on a grid of 8 columns x 5 rows across a pipe of width 8 mm,
    /// with v_y = f(x).
    fn plug(f: impl Fn(f64) -> f64) -> (Snapshot, Pipe) {
        let pipe = Pipe::new(0.0, 8e-3);
        let mut s = Snapshot::default();
        for r in 0..5 {
            for c in 0..8 {
                let x = (c as f64 + 0.5) * 1e-3;
                s.id.push(s.id.len());
                s.pos.push(Vec2::new(x, r as f64 * 1e-3));
                s.vel.push(Vec2::new(0.0, f(x)));
                s.spin.push(0.0);
                s.radius.push(0.5e-3);
                s.mass.push(1.0 + r as f64);
            }
        }
        (s, pipe)
    }

    #[test]
    fn profile_and_layers_of_a_plug_flow_with_slow_walls() {
        // Outer columns at -0.1 m/s, inner ones at -0.3 m/s: the shear line
        // sits one column (1 mm) from each wall.
        let (s, pipe) = plug(|x| {
            if !(1e-3..=7e-3).contains(&x) {
                -0.1
            } else {
                -0.3
            }
        });
        let prof = velocity_profile(&s, &pipe, 8);
        assert_eq!(prof.len(), 8);
        assert_relative_eq!(prof[0].0, 0.5e-3);
        assert_eq!(prof[0].2, 5);
        assert_relative_eq!(prof[0].1, -0.1, epsilon = 1e-15);
        assert_relative_eq!(prof[3].1, -0.3, epsilon = 1e-15);
        let (wall, centre) = layer_velocities(&s, &pipe, 1e-3);
        assert_relative_eq!(wall, -0.1, epsilon = 1e-15);
        assert_relative_eq!(centre, -0.3, epsilon = 1e-15);
        let (l, r) = shear_lines(&prof, &pipe);
        let (l, r) = (l.unwrap(), r.unwrap());
        assert_relative_eq!(l.from_wall, 1e-3, epsilon = 1e-15);
        assert_relative_eq!(r.from_wall, 1e-3, epsilon = 1e-15);
        assert_relative_eq!(l.jump, 0.2, epsilon = 1e-15);
        assert_relative_eq!(r.jump, 0.2, epsilon = 1e-15);
    }

    #[test]
    fn centre_of_mass_is_mass_weighted() {
        // Row r has mass 1 + r at height r mm: y_cm = sum r (1+r) / sum (1+r)
        // = (0+2+6+12+20)/15 mm = 40/15 mm.
        let (s, _) = plug(|x| x);
        let (y, v) = centre_of_mass(&s);
        assert_relative_eq!(y, 40.0 / 15.0 * 1e-3, max_relative = 1e-14);
        assert_relative_eq!(v, 4e-3, max_relative = 1e-14);
    }

    #[test]
    fn free_fall_formula() {
        let (y, v) = free_fall(1.0, 0.5, -9.81, 0.1);
        assert_relative_eq!(y, 1.0 + 0.05 - 0.5 * 9.81 * 0.01, epsilon = 1e-15);
        assert_relative_eq!(v, 0.5 - 0.981, epsilon = 1e-15);
    }

    #[test]
    fn empty_column_gives_nan_and_no_shear_line() {
        let (mut s, pipe) = plug(|_| -1.0);
        // Remove the disks of column 0.
        let keep: Vec<usize> = (0..s.len()).filter(|&k| s.pos[k].x > 1e-3).collect();
        s.id = keep.iter().map(|&k| s.id[k]).collect();
        s.pos = keep.iter().map(|&k| s.pos[k]).collect();
        s.vel = keep.iter().map(|&k| s.vel[k]).collect();
        s.spin = keep.iter().map(|&k| s.spin[k]).collect();
        s.radius = keep.iter().map(|&k| s.radius[k]).collect();
        s.mass = keep.iter().map(|&k| s.mass[k]).collect();
        let prof = velocity_profile(&s, &pipe, 8);
        assert!(prof[0].1.is_nan());
        let (l, r) = shear_lines(&prof, &pipe);
        assert!(l.is_none());
        assert!(r.is_some());
    }
}
