//! The stress tensor in horizontal slices of the pipe, from collisions and
//! motion (`docs/pipe-fall.md`, "The stress in the pile").
//!
//! For a region of area `A` and a time window `T` the stress of a hard-disk
//! system is the kinetic part plus the collisional (virial) part,
//!
//! `sigma_ab = (1/A) [ <sum_i m_i u_ia u_ib> + (1/T) sum_collisions r_a dp_b ]`,
//!
//! where `u_i` is disk `i`'s velocity relative to the mean velocity of its
//! slice (so a pile falling as a block has no kinetic stress), `<..>` the
//! average over the window's samples, `dp` the impulse a collision gives
//! disk `i` and `r` the branch vector from the partner's centre to disk
//! `i`'s centre (`(a_i + a_j) n` for a pair at contact; from the contact
//! point, `a_i n`, for a wall or a wall disk). Compression is positive.
//!
//! Slices: each collision's moment `r (x) dp` is spread uniformly along its
//! branch vector and every slice takes the share of the branch that lies
//! inside it (a branch lying flat, `|r_y| ~ 0`, goes wholly to the slice of
//! disk `i`'s centre); a disk's kinetic term goes to the slice of its
//! centre. Averaged over a slice of height `h`, this is exactly the
//! average over the slice of the momentum flux through the horizontal
//! lines inside it (the method of planes, Todd, Evans and Daivis, Phys.
//! Rev. E 52, 1627 (1995)). In mechanical equilibrium that flux at height
//! `y` times the width `L` equals the weight of the disks whose centre lies
//! above `y`, plus what the walls carry (nothing, for frictionless flat
//! walls: no Janssen effect). [`StressProfile`] therefore also accumulates
//! the reference, the weight above averaged over each slice,
//! `W_k = |g| sum_i m_i clamp((y_i - y_k) / h, 0, 1)`, at the same samples.
//!
//! **Statistical error.** Over a window `T` the momentum balance of the
//! disks above the slice's lines is exact: `sigma_yy L = W + dQ / T`, with
//! `Q_k = sum_i m_i v_iy clamp((y_i - y_k) / h, 0, 1)` the vertical momentum
//! above, averaged over the slice like `W`, and `dQ` its change over the
//! window. In a stationary pile `Q` fluctuates about zero (the pile
//! breathes and bounces on its bottom), so the window's `sigma_yy` scatters
//! about `W` by `dQ / (T L)`: [`SliceStress::yy_noise`] estimates that as
//! `sqrt(2) sd(Q) / (T L)` from the window's samples of `Q` (the
//! difference of two values of standard deviation `sd(Q)` that the window
//! decorrelates). Block averages inside the window would not do: by the
//! same balance, neighbouring blocks are anti-correlated, and their scatter
//! overstates the window's noise several times.
//!
//! Units: masses are per unit length of cylinder (kg/m), so the stress is in
//! Pa and `sigma_yy L` and `W` are forces per unit length (N/m).

use super::profile::Slices;
use scene::{CollisionRecord, Partner, Snapshot, Vec2};
use serde::{Deserialize, Serialize};

/// The stress of one slice over one window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SliceStress {
    /// Centre height of the slice, m.
    pub y: f64,
    /// `sigma_xx`, Pa.
    pub xx: f64,
    /// `sigma_yy`, Pa.
    pub yy: f64,
    /// `sigma_xy` (the symmetric part, `(sigma_xy + sigma_yx) / 2`), Pa.
    pub xy: f64,
    /// The kinetic part of `sigma_yy`, Pa.
    pub yy_kinetic: f64,
    /// The weight of the disks above, averaged over the slice, per unit
    /// width (`W_k / L`), Pa: what `sigma_yy` equals in hydrostatic
    /// balance.
    pub weight: f64,
    /// The statistical error of `yy` over the window,
    /// `sqrt(2) sd(Q) / (T L)` (module docs), Pa; NaN with fewer than two
    /// samples.
    pub yy_noise: f64,
    /// Collisions whose branch vector reaches into the slice.
    pub collisions: u64,
}

/// Accumulates the stress of every slice over a time window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StressProfile {
    y0: f64,
    dy: f64,
    n: usize,
    /// Pipe width, m.
    width: f64,
    /// Radius of every scene disk, m (for the branch vectors).
    radius: Vec<f64>,
    /// Start of the window, s.
    t_start: f64,
    /// Per slice, the collisional moments `[r_x dp_x, r_x dp_y, r_y dp_x,
    /// r_y dp_y]`, kg m^2/s.
    moments: Vec<[f64; 4]>,
    /// Per slice, the sums over samples of `[m u_x u_x, m u_x u_y, m u_y u_y]`.
    kinetic: Vec<[f64; 3]>,
    /// Per slice, the sum over samples of the weight above, N/m.
    weight: Vec<f64>,
    /// Per slice, the sums over samples of the momentum above `Q` and of
    /// its square.
    q_sum: Vec<f64>,
    q_sq: Vec<f64>,
    /// Per slice, collisions reaching into it.
    collisions: Vec<u64>,
    samples: usize,
}

impl StressProfile {
    /// An empty accumulator over `slices` for a pipe of `width` m, whose
    /// disks have radii `radius` (by scene index), starting at `t_start` s.
    pub fn new(slices: &Slices, width: f64, radius: Vec<f64>, t_start: f64) -> Self {
        Self {
            y0: slices.y0,
            dy: slices.dy,
            n: slices.n,
            width,
            radius,
            t_start,
            moments: vec![[0.0; 4]; slices.n],
            kinetic: vec![[0.0; 3]; slices.n],
            weight: vec![0.0; slices.n],
            q_sum: vec![0.0; slices.n],
            q_sq: vec![0.0; slices.n],
            collisions: vec![0; slices.n],
            samples: 0,
        }
    }

    /// The slices.
    pub fn slices(&self) -> Slices {
        Slices {
            y0: self.y0,
            dy: self.dy,
            n: self.n,
        }
    }

    /// Start of the window, s.
    pub fn t_start(&self) -> f64 {
        self.t_start
    }

    /// Samples of the kinetic part taken so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Empties the accumulator and starts a new window at `t_start` s.
    pub fn restart(&mut self, t_start: f64) {
        self.t_start = t_start;
        self.moments.iter_mut().for_each(|m| *m = [0.0; 4]);
        self.kinetic.iter_mut().for_each(|m| *m = [0.0; 3]);
        self.weight.iter_mut().for_each(|w| *w = 0.0);
        self.q_sum.iter_mut().for_each(|w| *w = 0.0);
        self.q_sq.iter_mut().for_each(|w| *w = 0.0);
        self.collisions.iter_mut().for_each(|c| *c = 0);
        self.samples = 0;
    }

    /// Adds one collision. Records without a position (DEM contacts) and of
    /// unknown disks are ignored.
    pub fn record(&mut self, rec: &CollisionRecord) {
        let Some(pos) = rec.pos else { return };
        let Some(&a_i) = self.radius.get(rec.i) else {
            return;
        };
        let reach = match rec.partner {
            Partner::Disk(j) => match self.radius.get(j) {
                Some(&a_j) => a_i + a_j,
                None => return,
            },
            Partner::Wall(_) => a_i,
        };
        self.deposit(pos.y, reach * rec.normal, rec.impulse);
    }

    /// Adds the moment `r (x) dp` of a branch vector `r` ending at the
    /// centre height `y_i`, spread along the branch.
    pub fn deposit(&mut self, y_i: f64, r: Vec2, dp: Vec2) {
        let m = [r.x * dp.x, r.x * dp.y, r.y * dp.x, r.y * dp.y];
        let (lo, hi) = (y_i - r.y.max(0.0), y_i - r.y.min(0.0));
        let span = hi - lo;
        let slice = |y: f64| ((y - self.y0) / self.dy).floor();
        if span <= 1e-12 * r.length() {
            let k = slice(y_i);
            if k >= 0.0 && k < self.n as f64 {
                self.add(k as usize, m, 1.0);
            }
            return;
        }
        let (k_lo, k_hi) = (slice(lo).max(0.0), slice(hi).min(self.n as f64 - 1.0));
        if k_hi < k_lo {
            return;
        }
        for k in k_lo as usize..=k_hi as usize {
            let a = self.y0 + k as f64 * self.dy;
            let share = ((hi.min(a + self.dy) - lo.max(a)) / span).max(0.0);
            if share > 0.0 {
                self.add(k, m, share);
            }
        }
    }

    fn add(&mut self, k: usize, m: [f64; 4], share: f64) {
        for (s, v) in self.moments[k].iter_mut().zip(m) {
            *s += share * v;
        }
        self.collisions[k] += 1;
    }

    /// Adds one sample of the kinetic part and of the weight above, from
    /// the disks' state `snap` under gravity `g_abs` (m/s^2, its modulus).
    pub fn sample(&mut self, snap: &Snapshot, g_abs: f64) {
        let n = self.n;
        let slice_of = |y: f64| {
            let k = ((y - self.y0) / self.dy).floor();
            (k >= 0.0 && k < n as f64).then_some(k as usize)
        };
        // Mean velocity of each slice (mass-weighted).
        let mut mass = vec![0.0; n];
        let mut mom = vec![Vec2::ZERO; n];
        // Weight above: the mass above each slice's top, plus each disk's
        // share inside its own slice.
        let mut inside = vec![0.0; n];
        let mut above_all = 0.0;
        let mut q_inside = vec![0.0; n];
        let mut q_above_all = 0.0;
        for k in 0..snap.len() {
            let (p, v, m) = (snap.pos[k], snap.vel[k], snap.mass[k]);
            match slice_of(p.y) {
                Some(s) => {
                    mass[s] += m;
                    mom[s] += m * v;
                    let y_s = self.y0 + s as f64 * self.dy;
                    inside[s] += m * (p.y - y_s) / self.dy;
                    q_inside[s] += m * v.y * (p.y - y_s) / self.dy;
                }
                None if p.y >= self.y0 + n as f64 * self.dy => {
                    above_all += m;
                    q_above_all += m * v.y;
                }
                None => {}
            }
        }
        let mut above = above_all;
        let mut q_above = q_above_all;
        for s in (0..n).rev() {
            self.weight[s] += g_abs * (above + inside[s]);
            above += mass[s];
            let q = q_above + q_inside[s];
            self.q_sum[s] += q;
            self.q_sq[s] += q * q;
            q_above += mom[s].y;
        }
        for k in 0..snap.len() {
            let Some(s) = slice_of(snap.pos[k].y) else {
                continue;
            };
            let u = snap.vel[k] - mom[s] / mass[s];
            let m = snap.mass[k];
            let e = &mut self.kinetic[s];
            e[0] += m * u.x * u.x;
            e[1] += m * u.x * u.y;
            e[2] += m * u.y * u.y;
        }
        self.samples += 1;
    }

    /// The stress of every slice over the window `[t_start, t_end]`.
    /// Without a sample the kinetic part counts as zero and the weight is
    /// NaN; an empty window makes the collisional part NaN.
    pub fn stress(&self, t_end: f64) -> Vec<SliceStress> {
        let t = t_end - self.t_start;
        let area = self.width * self.dy;
        let ns = self.samples as f64;
        (0..self.n)
            .map(|k| {
                let m = self.moments[k];
                let e = self.kinetic[k];
                let coll = |x: f64| if t > 0.0 { x / t } else { f64::NAN };
                let kin = |x: f64| if ns > 0.0 { x / ns } else { 0.0 };
                SliceStress {
                    y: self.y0 + (k as f64 + 0.5) * self.dy,
                    xx: (coll(m[0]) + kin(e[0])) / area,
                    yy: (coll(m[3]) + kin(e[2])) / area,
                    xy: (coll(0.5 * (m[1] + m[2])) + kin(e[1])) / area,
                    yy_kinetic: kin(e[2]) / area,
                    weight: if ns > 0.0 {
                        self.weight[k] / ns / self.width
                    } else {
                        f64::NAN
                    },
                    yy_noise: if ns > 1.0 && t > 0.0 {
                        let mean = self.q_sum[k] / ns;
                        let var = (self.q_sq[k] / ns - mean * mean).max(0.0);
                        std::f64::consts::SQRT_2 * var.sqrt() / (t * self.width)
                    } else {
                        f64::NAN
                    },
                    collisions: self.collisions[k],
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slices(n: usize) -> Slices {
        Slices {
            y0: 0.0,
            dy: 1.0,
            n,
        }
    }

    #[test]
    fn a_branch_is_shared_by_the_slices_it_crosses() {
        let mut s = StressProfile::new(&slices(4), 2.0, vec![], 0.0);
        // A vertical branch from y = 0.5 to y = 2.5 (length 2): a quarter in
        // slice 0, half in slice 1, a quarter in slice 2.
        s.deposit(2.5, Vec2::new(0.0, 2.0), Vec2::new(0.0, 4.0));
        let st = s.stress(1.0);
        // r_y dp_y = 8, over area 2 and window 1.
        let yy: Vec<f64> = st.iter().map(|x| x.yy).collect();
        assert_eq!(yy, vec![1.0, 2.0, 1.0, 0.0]);
        assert_eq!(st[3].collisions, 0);
        // A flat branch goes to its centre's slice, in xx only.
        s.restart(0.0);
        s.deposit(3.2, Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0));
        let st = s.stress(1.0);
        assert_eq!(st[3].xx, 1.0);
        assert_eq!(st[3].yy, 0.0);
        assert_eq!(st[2].xx, 0.0);
    }

    #[test]
    fn weight_above_is_exact_for_a_column() {
        // Three unit masses at heights 0.5, 1.5 and 1.75 in slices of 1:
        // slice 0 carries 2 above its top plus half a mass, slice 1 carries
        // 0.5 + 0.75, slice 2 nothing.
        let snap = Snapshot {
            time: 0.0,
            id: vec![0, 1, 2],
            pos: vec![
                Vec2::new(0.0, 0.5),
                Vec2::new(0.0, 1.5),
                Vec2::new(0.0, 1.75),
            ],
            vel: vec![
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(0.0, -1.0),
            ],
            spin: vec![0.0; 3],
            radius: vec![0.1; 3],
            mass: vec![1.0; 3],
        };
        let mut s = StressProfile::new(&slices(3), 1.0, vec![0.1; 3], 0.0);
        s.sample(&snap, 2.0);
        let st = s.stress(1.0);
        assert_eq!(st[0].weight, 2.0 * 2.5);
        assert_eq!(st[1].weight, 2.0 * 1.25);
        assert_eq!(st[2].weight, 0.0);
        // Kinetic: one disk alone in slice 0 has no velocity relative to its
        // slice; the two in slice 1 move at +-1 about a zero mean.
        assert_eq!(st[0].yy_kinetic, 0.0);
        assert_eq!(st[1].yy_kinetic, 2.0);
        assert_eq!(st[1].xx, 0.0);
    }

    #[test]
    fn a_record_uses_the_contact_distance_as_branch() {
        // Disk 0 (radius 0.5) sits on disk 1 (radius 0.5): branch (0, 1)
        // from y = 0.5 to y = 1.5, impulse 1 upwards on disk 0.
        let mut s = StressProfile::new(&slices(2), 1.0, vec![0.5, 0.5], 0.0);
        s.record(&CollisionRecord {
            time: 0.0,
            i: 0,
            partner: Partner::Disk(1),
            normal: Vec2::Y,
            impulse: Vec2::Y,
            pos: Some(Vec2::new(0.0, 1.5)),
            energy_lost: 0.0,
        });
        // On the bottom wall at y = 0: branch from the contact point, a_i.
        s.record(&CollisionRecord {
            time: 0.0,
            i: 1,
            partner: Partner::Wall(0),
            normal: Vec2::Y,
            impulse: Vec2::Y,
            pos: Some(Vec2::new(0.0, 0.5)),
            energy_lost: 0.0,
        });
        // Without a position: ignored.
        s.record(&CollisionRecord {
            time: 0.0,
            i: 1,
            partner: Partner::Wall(0),
            normal: Vec2::Y,
            impulse: Vec2::Y,
            pos: None,
            energy_lost: 0.0,
        });
        let st = s.stress(2.0);
        assert_eq!(st[0].yy, (0.5 + 0.5) / 2.0);
        assert_eq!(st[1].yy, 0.5 / 2.0);
    }
}
