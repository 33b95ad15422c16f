//! The cooling scenario's initial state: equal disks placed at random in a
//! periodic square box, with Maxwellian velocities and spins.
//!
//! - **Random numbers**: PCG32 (M. E. O'Neill, "PCG: A family of simple
//!   fast space-efficient statistically good algorithms for random number
//!   generation", HMC-CS-2014-0905 (2014); the XSH-RR output of a 64-bit
//!   LCG, `pcg32_srandom_r` seeding with stream 0), seeded from the
//!   scenario's `u64` seed: the same seed gives the same state on every
//!   platform. Uniform `f64` from the top 53 of 64 bits; normal deviates by
//!   Box-Muller.
//! - **Positions**: random sequential addition (RSA): uniform trial
//!   positions, kept when they clear every disk already placed by
//!   `sigma (1 + GAP)` (minimum image), found through a cell grid. RSA
//!   jams near area fraction 0.547 in 2D (Hinrichsen, Feder, Jossang,
//!   J. Stat. Phys. 44, 793 (1986)), so area fractions up to
//!   [`MAX_FRACTION`] are accepted; its pair structure is not that of the
//!   equilibrium fluid, so the scenario relaxes it by an elastic run first.
//! - **Velocities**: components normal with zero mean; the mean momentum
//!   removed; rescaled so that `T_tr = m <v^2> / 2` is exactly the target.
//!   **Spins**: normal, mean removed, rescaled to `T_rot = I <w^2>`.

use std::f64::consts::PI;

/// The largest area fraction the random placement is asked for: RSA jams at
/// 0.547, and the last few per cent take very many trials.
pub const MAX_FRACTION: f64 = 0.5;

/// Relative clearance between placed disks: far above round-off, far below
/// anything the dynamics notices.
const GAP: f64 = 1e-9;

/// PCG32 (`rand_pcg::Pcg32`: a 64-bit LCG with the XSH-RR output
/// function, module docs) with the uniform and normal deviates the
/// initial state draws.
#[derive(Debug, Clone)]
pub struct Pcg32(rand_pcg::Pcg32);

impl Pcg32 {
    /// The generator `pcg32_srandom_r(seed, 0)` (stream 0: increment 1).
    pub fn new(seed: u64) -> Self {
        Self(rand_pcg::Pcg32::new(seed, 0))
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        rand_pcg::rand_core::RngCore::next_u32(&mut self.0)
    }

    /// Uniform in `[0, 1)`, from 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        let bits = ((self.next_u32() as u64) << 32) | self.next_u32() as u64;
        (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate (Box-Muller, cosine branch).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

/// Places `n` disks of diameter `sigma` at random (RSA) in the periodic
/// square `[0, side)^2`. `None` if `max_trials` trial positions were not
/// enough.
pub fn random_positions(
    n: usize,
    sigma: f64,
    side: f64,
    rng: &mut Pcg32,
    max_trials: u64,
) -> Option<Vec<[f64; 2]>> {
    let cells = ((side / sigma).floor() as usize).clamp(1, 4096);
    let cell = side / cells as f64;
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); cells * cells];
    let mut pos: Vec<[f64; 2]> = Vec::with_capacity(n);
    let clear2 = (sigma * (1.0 + GAP)).powi(2);
    let min_image = |d: f64| d - side * (d / side).round();
    let mut trials = 0u64;
    while pos.len() < n {
        if trials >= max_trials {
            return None;
        }
        trials += 1;
        let p = [rng.uniform() * side, rng.uniform() * side];
        let cx = ((p[0] / cell) as usize).min(cells - 1);
        let cy = ((p[1] / cell) as usize).min(cells - 1);
        let mut free = true;
        // Cells are at least sigma wide, so the 3 x 3 block holds every
        // disk within sigma (fewer than 3 cells: all of them).
        let span: Vec<isize> = if cells >= 3 {
            vec![-1, 0, 1]
        } else {
            (0..cells as isize).collect()
        };
        'scan: for &dy in &span {
            for &dx in &span {
                let (x, y) = if cells >= 3 {
                    (
                        (cx as isize + dx).rem_euclid(cells as isize) as usize,
                        (cy as isize + dy).rem_euclid(cells as isize) as usize,
                    )
                } else {
                    (dx as usize, dy as usize)
                };
                for &k in &grid[y * cells + x] {
                    let ddx = min_image(p[0] - pos[k][0]);
                    let ddy = min_image(p[1] - pos[k][1]);
                    if ddx * ddx + ddy * ddy < clear2 {
                        free = false;
                        break 'scan;
                    }
                }
            }
        }
        if free {
            grid[cy * cells + cx].push(pos.len());
            pos.push(p);
        }
    }
    Some(pos)
}

/// `n` velocities with zero total momentum (equal masses) and
/// `m <v^2> / 2 = t_tr` exactly, for disks of mass `mass`.
pub fn maxwell_velocities(n: usize, mass: f64, t_tr: f64, rng: &mut Pcg32) -> Vec<[f64; 2]> {
    let mut v: Vec<[f64; 2]> = (0..n).map(|_| [rng.normal(), rng.normal()]).collect();
    let mean = v.iter().fold([0.0, 0.0], |a, x| [a[0] + x[0], a[1] + x[1]]);
    let mean = [mean[0] / n as f64, mean[1] / n as f64];
    for x in &mut v {
        x[0] -= mean[0];
        x[1] -= mean[1];
    }
    let v2 = v.iter().map(|x| x[0] * x[0] + x[1] * x[1]).sum::<f64>() / n as f64;
    let scale = if v2 > 0.0 {
        (2.0 * t_tr / (mass * v2)).sqrt()
    } else {
        0.0
    };
    for x in &mut v {
        x[0] *= scale;
        x[1] *= scale;
    }
    v
}

/// `n` spins with zero mean and `I <w^2> = t_rot` exactly.
pub fn maxwell_spins(n: usize, inertia: f64, t_rot: f64, rng: &mut Pcg32) -> Vec<f64> {
    let mut w: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let mean = w.iter().sum::<f64>() / n as f64;
    for x in &mut w {
        *x -= mean;
    }
    let w2 = w.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let scale = if w2 > 0.0 {
        (t_rot / (inertia * w2)).sqrt()
    } else {
        0.0
    };
    for x in &mut w {
        *x *= scale;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stream is `pcg32_srandom_r(seed, 0)` followed by
    /// `pcg32_random_r` (docs of the module): the reference algorithm,
    /// written out here, gives the same 32-bit words for several seeds.
    #[test]
    fn pcg32_is_the_reference_stream() {
        const MULT: u64 = 6364136223846793005;
        let step = |state: &mut u64| {
            let old = *state;
            *state = old.wrapping_mul(MULT).wrapping_add(1);
            ((((old >> 18) ^ old) >> 27) as u32).rotate_right((old >> 59) as u32)
        };
        for seed in [0, 1, 42, 1996, u64::MAX] {
            let mut state = 0u64;
            step(&mut state);
            state = state.wrapping_add(seed);
            step(&mut state);
            let mut r = Pcg32::new(seed);
            for k in 0..1000 {
                assert_eq!(r.next_u32(), step(&mut state), "seed {seed}, word {k}");
            }
        }
    }

    #[test]
    fn pcg32_is_deterministic_and_uniform() {
        let mut a = Pcg32::new(42);
        let mut b = Pcg32::new(42);
        let xs: Vec<f64> = (0..20000).map(|_| a.uniform()).collect();
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert_eq!(xs[..5], (0..5).map(|_| b.uniform()).collect::<Vec<_>>()[..]);
        assert_ne!(Pcg32::new(43).uniform(), xs[0]);
        // Mean of 20000 uniforms: 1/2 with standard error 1/sqrt(12 * 20000)
        // = 0.002; 0.01 is five standard errors.
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }

    #[test]
    fn normal_deviates_have_unit_variance() {
        let mut r = Pcg32::new(7);
        let xs: Vec<f64> = (0..20000).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        // Standard errors: 1/sqrt(20000) = 0.007 for the mean, sqrt(2/20000)
        // = 0.01 for the variance; bounds are four of them.
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.04, "{var}");
    }

    #[test]
    fn random_positions_keep_apart_in_the_periodic_box() {
        let mut r = Pcg32::new(3);
        let (n, sigma) = (300, 1.0);
        let side = (n as f64 * PI * 0.25 / 0.4).sqrt(); // area fraction 0.4
        let p = random_positions(n, sigma, side, &mut r, 10_000_000).unwrap();
        assert_eq!(p.len(), n);
        let mi = |d: f64| d - side * (d / side).round();
        for i in 0..n {
            assert!(p[i].iter().all(|&c| (0.0..side).contains(&c)));
            for j in 0..i {
                let d = mi(p[i][0] - p[j][0]).hypot(mi(p[i][1] - p[j][1]));
                assert!(d >= sigma, "{i} {j} {d}");
            }
        }
        // Past the jamming fraction (0.547) the placement must give up.
        let side = (n as f64 * PI * 0.25 / 0.6).sqrt();
        assert!(random_positions(n, sigma, side, &mut r, 200_000).is_none());
    }

    #[test]
    fn maxwell_states_hit_their_temperatures_exactly() {
        let mut r = Pcg32::new(11);
        let v = maxwell_velocities(100, 2.0, 3.0, &mut r);
        let p = v.iter().fold([0.0, 0.0], |a, x| [a[0] + x[0], a[1] + x[1]]);
        assert!(p[0].abs() < 1e-12 && p[1].abs() < 1e-12);
        let t = v
            .iter()
            .map(|x| 2.0 * (x[0] * x[0] + x[1] * x[1]) / 2.0)
            .sum::<f64>()
            / 100.0;
        assert!((t - 3.0).abs() < 1e-12, "{t}");
        let w = maxwell_spins(100, 0.5, 2.0, &mut r);
        let t_rot = w.iter().map(|x| 0.5 * x * x).sum::<f64>() / 100.0;
        assert!((t_rot - 2.0).abs() < 1e-12, "{t_rot}");
        assert!(maxwell_spins(10, 0.5, 0.0, &mut r)
            .iter()
            .all(|&x| x == 0.0));
    }
}
