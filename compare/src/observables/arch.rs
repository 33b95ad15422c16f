//! Measures of the monodisperse contrast (`docs/pipe-fall.md`, "The
//! monodisperse contrast"): dilution bands (a density-based view of a
//! crack), the dynamic arch, and the front of activity after `t = 0`.
//!
//! All work on horizontal slices ([`Slices`]) of the pipe at one sample:
//!
//! - **Dilution band**: a slice inside the dense pile whose packing
//!   fraction `phi_k` is a local minimum and lies more than
//!   [`BandParams::drop`] below the smaller of the mean fractions of the
//!   [`BandParams::reach`] slices above and below it, both of which are
//!   dense (`>= BandParams::dense`). Its *opening* is the height of empty
//!   space the dip amounts to, `dy (1 - phi_k / phi_ref)`, m. A crack first
//!   shows as such a dip, before a clear gap opens across the width (the
//!   gap detector of [`super::cracks`]).
//! - **Dynamic arch**: a run of *hot* slices, at least
//!   [`ArchParams::min_height_d0`] mean diameters high, in which the mean
//!   activity is at least [`ArchParams::activity_factor`] times the median
//!   over the pile's dense slices (and at least
//!   [`ArchParams::min_activity`]) and `sigma_yy` at least
//!   [`ArchParams::stress_factor`] times the median over the same slices;
//!   the active disks (activity above the same threshold) of the run must
//!   reach every one of [`ArchParams::columns`] columns across the width
//!   (it spans the pipe), and the run's mean `v_y` must exceed that of the
//!   disks in the [`ArchParams::min_height_d0`] diameters below it (it falls
//!   slower than they do). Of several, the one with the largest summed
//!   activity is taken.
//! - **Activity front**: each slice of the initial pile records the first
//!   sample time after `t = 0` at which its mean activity reaches
//!   [`FRONT_ACTIVITY`]; the front starts at the slice reached first, and
//!   its speed is the least-squares slope of distance from the start
//!   against arrival time over the slices reached.

use super::cracks::Crack;
use super::profile::Slices;
use super::Pipe;
use scene::Snapshot;
use serde::{Deserialize, Serialize};

/// Criteria of a dilution band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandParams {
    /// Relative drop of `phi` below its surroundings. Default 0.1: the
    /// slice-to-slice scatter of a dense pile is a few per cent; a clear
    /// gap of a tenth of a diameter in a slice of one diameter drops it by
    /// a tenth.
    pub drop: f64,
    /// Slices averaged on each side. Default 3.
    pub reach: usize,
    /// Both sides must have at least this packing fraction. Default 0.6.
    pub dense: f64,
}

impl Default for BandParams {
    fn default() -> Self {
        Self {
            drop: 0.1,
            reach: 3,
            dense: 0.6,
        }
    }
}

/// The dilution bands of a packing profile `phi` over `slices`, as
/// [`Crack`]s (so the crack tracker follows them): `y` the slice centre,
/// `y_lo`/`y_hi` its edges, `width` and `min_width` the opening, the disks
/// counted by centre below and above, `v_y` the mass-weighted mean of the
/// disks whose centre is in the slice or its two neighbours.
pub fn dilution_bands(
    snap: &Snapshot,
    phi: &[f64],
    slices: &Slices,
    bp: &BandParams,
) -> Vec<Crack> {
    let r = bp.reach;
    let n = phi.len();
    let mut out = Vec::new();
    if n < 2 * r + 1 || r == 0 {
        return out;
    }
    for k in r..n - r {
        let below = phi[k - r..k].iter().sum::<f64>() / r as f64;
        let above = phi[k + 1..=k + r].iter().sum::<f64>() / r as f64;
        let reference = below.min(above);
        let local_min = phi[k] <= phi[k - 1] && phi[k] < phi[k + 1];
        if reference >= bp.dense && local_min && phi[k] < (1.0 - bp.drop) * reference {
            let y = slices.centre(k);
            let opening = slices.dy * (1.0 - phi[k] / reference);
            let (mut m, mut mv, mut lo, mut hi) = (0.0, 0.0, 0, 0);
            for (p, (v, &mass)) in snap.pos.iter().zip(snap.vel.iter().zip(&snap.mass)) {
                if p.y < y {
                    lo += 1;
                } else {
                    hi += 1;
                }
                if (p.y - y).abs() < 1.5 * slices.dy {
                    m += mass;
                    mv += mass * v.y;
                }
            }
            out.push(Crack {
                y,
                y_lo: y - 0.5 * slices.dy,
                y_hi: y + 0.5 * slices.dy,
                width: opening,
                min_width: opening,
                disks_above: hi,
                disks_below: lo,
                v_y: if m > 0.0 { mv / m } else { 0.0 },
            });
        }
    }
    out
}

/// Criteria of a dynamic arch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArchParams {
    /// Hot slices have at least this times the median activity of the
    /// pile's dense slices. Default 2.
    pub activity_factor: f64,
    /// ... and at least this activity (collisions per disk in the window).
    /// Default 10: fewer is a quiet pile, whatever its median.
    pub min_activity: f64,
    /// Hot slices have at least this times the median `sigma_yy` of the
    /// pile's dense slices. Default 2.
    pub stress_factor: f64,
    /// Smallest height of an arch, in mean diameters. Default 3.
    pub min_height_d0: f64,
    /// Columns across the width that the arch's active disks must all
    /// reach. Default 4.
    pub columns: usize,
    /// Slices with at least this packing fraction belong to the pile (the
    /// medians' reference). Default 0.5.
    pub dense: f64,
}

impl Default for ArchParams {
    fn default() -> Self {
        Self {
            activity_factor: 2.0,
            min_activity: 10.0,
            stress_factor: 2.0,
            min_height_d0: 3.0,
            columns: 4,
            dense: 0.5,
        }
    }
}

/// A dynamic arch at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Arch {
    /// Bottom and top of its slices, m.
    pub y_lo: f64,
    /// Top of its slices, m.
    pub y_hi: f64,
    /// Mean activity of its disks.
    pub activity: f64,
    /// Mean `sigma_yy` of its slices, Pa.
    pub sigma_yy: f64,
    /// Mass-weighted mean `v_y` of its disks, m/s.
    pub v_y: f64,
    /// The same of the disks below it, m/s.
    pub v_y_below: f64,
    /// Neighbour spin correlation of its disks (negative: alternating
    /// spins), `None` with fewer than two neighbour pairs.
    pub spin: Option<f64>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The dynamic arch of one sample, if any: `activity` by scene index,
/// `phi` and `sigma_yy` per slice, `d0` the mean diameter, `spin_tol` the
/// neighbour tolerance of the spin correlation.
#[allow(clippy::too_many_arguments)]
pub fn find_arch(
    snap: &Snapshot,
    activity: &[u32],
    pipe: &Pipe,
    slices: &Slices,
    phi: &[f64],
    sigma_yy: &[f64],
    d0: f64,
    spin_tol: f64,
    ap: &ArchParams,
) -> Option<Arch> {
    let n = slices.n.min(phi.len()).min(sigma_yy.len());
    let slice_of = |y: f64| {
        let k = ((y - slices.y0) / slices.dy).floor();
        (k >= 0.0 && (k as usize) < n).then_some(k as usize)
    };
    let mut act_sum = vec![0.0; n];
    let mut count = vec![0usize; n];
    for (k, p) in snap.pos.iter().enumerate() {
        if let Some(s) = slice_of(p.y) {
            act_sum[s] += activity[snap.id[k]] as f64;
            count[s] += 1;
        }
    }
    let act: Vec<f64> = (0..n)
        .map(|s| {
            if count[s] > 0 {
                act_sum[s] / count[s] as f64
            } else {
                0.0
            }
        })
        .collect();
    let dense: Vec<usize> = (0..n).filter(|&s| phi[s] >= ap.dense).collect();
    let a_med = median(dense.iter().map(|&s| act[s]).collect());
    let s_med = median(dense.iter().map(|&s| sigma_yy[s]).collect());
    if !a_med.is_finite() || !s_med.is_finite() {
        return None;
    }
    let a_thr = (ap.activity_factor * a_med).max(ap.min_activity);
    let s_thr = ap.stress_factor * s_med;
    let hot: Vec<bool> = (0..n)
        .map(|s| phi[s] >= ap.dense && act[s] >= a_thr && sigma_yy[s] >= s_thr && s_thr > 0.0)
        .collect();
    let min_slices = (ap.min_height_d0 * d0 / slices.dy).ceil() as usize;
    let mut best: Option<(f64, Arch)> = None;
    let mut s = 0;
    while s < n {
        if !hot[s] {
            s += 1;
            continue;
        }
        let start = s;
        while s < n && hot[s] {
            s += 1;
        }
        if s - start < min_slices.max(1) {
            continue;
        }
        let (y_lo, y_hi) = (
            slices.y0 + start as f64 * slices.dy,
            slices.y0 + s as f64 * slices.dy,
        );
        let below_lo = y_lo - ap.min_height_d0 * d0;
        let mut cols = vec![false; ap.columns.max(1)];
        let (mut m, mut mv, mut mb, mut mvb, mut a_tot, mut n_in) = (0.0, 0.0, 0.0, 0.0, 0.0, 0);
        let mut band = Snapshot::default();
        for k in 0..snap.len() {
            let (p, v, mass) = (snap.pos[k], snap.vel[k], snap.mass[k]);
            let a = activity[snap.id[k]] as f64;
            if p.y >= y_lo && p.y < y_hi {
                m += mass;
                mv += mass * v.y;
                a_tot += a;
                n_in += 1;
                if a >= a_thr {
                    let nc = cols.len();
                    let c = ((p.x - pipe.x_left) / pipe.width() * nc as f64).floor();
                    cols[(c.max(0.0) as usize).min(nc - 1)] = true;
                }
                band.id.push(snap.id[k]);
                band.pos.push(p);
                band.vel.push(v);
                band.spin.push(snap.spin[k]);
                band.radius.push(snap.radius[k]);
                band.mass.push(mass);
            } else if p.y >= below_lo && p.y < y_lo {
                mb += mass;
                mvb += mass * v.y;
            }
        }
        if !cols.iter().all(|&c| c) || mb == 0.0 || m == 0.0 {
            continue;
        }
        let (v_y, v_y_below) = (mv / m, mvb / mb);
        if v_y <= v_y_below {
            continue;
        }
        let arch = Arch {
            y_lo,
            y_hi,
            activity: a_tot / n_in as f64,
            sigma_yy: sigma_yy[start..s].iter().sum::<f64>() / (s - start) as f64,
            v_y,
            v_y_below,
            spin: super::spin::neighbour_spin_correlation(&band, spin_tol),
        };
        if best.as_ref().is_none_or(|(b, _)| a_tot > *b) {
            best = Some((a_tot, arch));
        }
    }
    best.map(|(_, a)| a)
}

/// Mean activity per disk in a slice at which the activity front has
/// reached it: 30 collisions per window (one every 33 microseconds in the
/// paper's 1 ms window), ten times the quiet pile's and a tenth of the
/// paper's black.
pub const FRONT_ACTIVITY: f64 = 30.0;

/// Records when the activity front reaches each slice of the initial pile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActivityFront {
    y0: f64,
    dy: f64,
    /// First arrival time of each slice, s (NaN: not yet).
    arrival: Vec<f64>,
}

/// Where the front started and how fast it ran.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Front {
    /// Height of the slice reached first, m.
    pub y_start: f64,
    /// When, s.
    pub t_start: f64,
    /// Least-squares speed away from the start, m/s (NaN with fewer than
    /// three slices reached at distinct times).
    pub speed: f64,
    /// Fraction of the pile's slices reached.
    pub reached: f64,
}

impl ActivityFront {
    /// A front over the slices of `slices` that lie in `[y_bottom, y_top]`
    /// (the initial pile), m.
    pub fn new(slices: &Slices, y_bottom: f64, y_top: f64) -> Self {
        let k0 = ((y_bottom - slices.y0) / slices.dy).floor().max(0.0) as usize;
        let k1 = (((y_top - slices.y0) / slices.dy).floor().max(0.0) as usize).min(slices.n);
        Self {
            y0: slices.y0 + k0 as f64 * slices.dy,
            dy: slices.dy,
            arrival: vec![f64::NAN; k1.saturating_sub(k0)],
        }
    }

    /// Feeds the sample at `t` (s, `> 0`): the activity by scene index of
    /// the disks of `snap`. The front's slices are fixed to the initial
    /// pile, so a slice's activity is that of the disks now in it.
    pub fn update(&mut self, t: f64, snap: &Snapshot, activity: &[u32]) {
        let n = self.arrival.len();
        let mut sum = vec![0.0; n];
        let mut count = vec![0usize; n];
        for (k, p) in snap.pos.iter().enumerate() {
            let s = ((p.y - self.y0) / self.dy).floor();
            if s >= 0.0 && (s as usize) < n {
                sum[s as usize] += activity[snap.id[k]] as f64;
                count[s as usize] += 1;
            }
        }
        for s in 0..n {
            if self.arrival[s].is_nan()
                && count[s] > 0
                && sum[s] / count[s] as f64 >= FRONT_ACTIVITY
            {
                self.arrival[s] = t;
            }
        }
    }

    /// The front so far (`None` if no slice was reached).
    pub fn front(&self) -> Option<Front> {
        let reached: Vec<(f64, f64)> = self
            .arrival
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_finite())
            .map(|(s, &t)| (self.y0 + (s as f64 + 0.5) * self.dy, t))
            .collect();
        let &(y_start, t_start) = reached
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)))?;
        // Slope of distance against time.
        let pts: Vec<(f64, f64)> = reached
            .iter()
            .map(|&(y, t)| (t - t_start, (y - y_start).abs()))
            .collect();
        let nt = pts.len() as f64;
        let (mt, md) = (
            pts.iter().map(|p| p.0).sum::<f64>() / nt,
            pts.iter().map(|p| p.1).sum::<f64>() / nt,
        );
        let stt: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
        let std: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - md)).sum();
        let distinct = {
            let mut ts: Vec<f64> = pts.iter().map(|p| p.0).collect();
            ts.sort_by(f64::total_cmp);
            ts.dedup();
            ts.len()
        };
        Some(Front {
            y_start,
            t_start,
            speed: if distinct >= 3 && stt > 0.0 {
                std / stt
            } else {
                f64::NAN
            },
            reached: reached.len() as f64 / self.arrival.len().max(1) as f64,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::Vec2;

    fn column(ys: &[f64]) -> Snapshot {
        let n = ys.len();
        Snapshot {
            time: 0.0,
            id: (0..n).collect(),
            pos: ys.iter().map(|&y| Vec2::new(0.5, y)).collect(),
            vel: vec![Vec2::ZERO; n],
            spin: vec![0.0; n],
            radius: vec![0.1; n],
            mass: vec![1.0; n],
        }
    }

    #[test]
    fn a_dip_in_a_dense_profile_is_a_band() {
        let s = Slices {
            y0: 0.0,
            dy: 1.0,
            n: 9,
        };
        let mut phi = vec![0.8; 9];
        phi[4] = 0.6;
        let b = dilution_bands(&column(&[1.0, 7.0]), &phi, &s, &BandParams::default());
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].y, 4.5);
        assert!((b[0].width - 0.25).abs() < 1e-12);
        assert_eq!((b[0].disks_below, b[0].disks_above), (1, 1));
        // A shallow dip (5 %) or a dip beside a dilute side is none.
        phi[4] = 0.76;
        assert!(dilution_bands(&column(&[]), &phi, &s, &BandParams::default()).is_empty());
        phi[4] = 0.6;
        phi[5..].iter_mut().for_each(|p| *p = 0.3);
        assert!(dilution_bands(&column(&[]), &phi, &s, &BandParams::default()).is_empty());
    }

    /// A 4 m wide pipe of ten 1 m slices, four disks per slice (one per
    /// column), hot (activity 50, stress 10) in slices 4 to 7, cold (1, 1)
    /// elsewhere; the hot band falls at `v_hot`, everything else at -0.5.
    fn banded(v_hot: f64) -> (Snapshot, Vec<u32>, Vec<f64>) {
        let mut s = Snapshot::default();
        let mut act = Vec::new();
        for k in 0..10 {
            for c in 0..4 {
                let hot = (4..8).contains(&k);
                s.id.push(s.pos.len());
                s.pos.push(Vec2::new(c as f64 + 0.5, k as f64 + 0.5));
                s.vel.push(Vec2::new(0.0, if hot { v_hot } else { -0.5 }));
                s.spin.push(if (k + c) % 2 == 0 { 1.0 } else { -1.0 });
                s.radius.push(0.5);
                s.mass.push(1.0);
                act.push(if hot { 50 } else { 1 });
            }
        }
        let sigma = (0..10)
            .map(|k| if (4..8).contains(&k) { 10.0 } else { 1.0 })
            .collect();
        (s, act, sigma)
    }

    #[test]
    fn a_hot_band_falling_slower_than_below_is_an_arch() {
        let pipe = Pipe::new(0.0, 4.0);
        let sl = Slices {
            y0: 0.0,
            dy: 1.0,
            n: 10,
        };
        let phi = vec![0.8; 10];
        let (s, act, sigma) = banded(-0.1);
        let a = find_arch(
            &s,
            &act,
            &pipe,
            &sl,
            &phi,
            &sigma,
            1.0,
            0.05,
            &ArchParams::default(),
        )
        .expect("an arch");
        assert_eq!((a.y_lo, a.y_hi), (4.0, 8.0));
        assert_eq!((a.activity, a.sigma_yy), (50.0, 10.0));
        // Mass-weighted means of 16 and 12 equal values: round-off only.
        assert!((a.v_y + 0.1).abs() < 1e-15 && (a.v_y_below + 0.5).abs() < 1e-15);
        // Touching neighbours with opposite spins: perfectly alternating.
        assert_eq!(a.spin, Some(-1.0));
        // Falling as fast as the disks below, or faster: no arch.
        let (s, act, sigma) = banded(-0.5);
        assert!(find_arch(
            &s,
            &act,
            &pipe,
            &sl,
            &phi,
            &sigma,
            1.0,
            0.05,
            &ArchParams::default()
        )
        .is_none());
        // Too thin (three diameters required): no arch.
        let ap = ArchParams {
            min_height_d0: 5.0,
            ..ArchParams::default()
        };
        let (s, act, sigma) = banded(-0.1);
        assert!(find_arch(&s, &act, &pipe, &sl, &phi, &sigma, 1.0, 0.05, &ap).is_none());
    }

    #[test]
    fn the_front_runs_at_the_speed_it_was_given() {
        let s = Slices {
            y0: 0.0,
            dy: 1.0,
            n: 10,
        };
        let mut f = ActivityFront::new(&s, 0.0, 10.0);
        let snap = column(&(0..10).map(|k| k as f64 + 0.5).collect::<Vec<_>>());
        // The front starts in slice 2 at t = 1 and moves 2 slices per unit
        // time both ways.
        for step in 1..=6 {
            let t = step as f64;
            let act: Vec<u32> = (0..10)
                .map(|k| {
                    let d = (k as f64 - 2.0).abs();
                    if d <= 2.0 * (t - 1.0) {
                        100
                    } else {
                        0
                    }
                })
                .collect();
            f.update(t, &snap, &act);
        }
        let fr = f.front().unwrap();
        assert_eq!((fr.y_start, fr.t_start), (2.5, 1.0));
        assert_eq!(fr.reached, 1.0);
        // Arrivals at distance d: t = 1 + ceil(d / 2); the fitted slope is
        // near 2 (the ceiling makes it a staircase).
        assert!((fr.speed - 2.0).abs() < 0.5, "{}", fr.speed);
    }
}
