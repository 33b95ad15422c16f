//! The measures of the monodisperse contrast at every sample of a
//! pipe-fall run ([`crate::observables::arch`]): dilution bands and their
//! tracks, the dynamic arch, the activity front; their tables (`bands.csv`,
//! `arch.csv`) and summary fields.

use crate::error::CompareError;
use crate::observables::arch::{
    dilution_bands, find_arch, ActivityFront, Arch, ArchParams, BandParams,
};
use crate::observables::cracks::CrackTracker;
use crate::observables::profile::Slices;
use crate::observables::Pipe;
use crate::output::{num, CsvOut};
use scene::Snapshot;
use serde::{Deserialize, Serialize};

/// The columns of `bands.csv`.
pub const BAND_COLUMNS: [&str; 6] = [
    "t_ms",
    "track",
    "y_mm",
    "opening_mm",
    "disks_above",
    "disks_below",
];

/// The columns of `arch.csv`.
pub const ARCH_COLUMNS: [&str; 9] = [
    "t_ms",
    "arch",
    "y_lo_mm",
    "y_hi_mm",
    "activity_mean",
    "sigma_yy_Pa",
    "vy_arch_m_s",
    "vy_below_m_s",
    "spin_neighbour",
];

/// What the contrast measures accumulate over a run (serializable: part of
/// a checkpoint).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Contrast {
    bands: CrackTracker,
    front: ActivityFront,
    /// Samples with an arch.
    arch_samples: usize,
    /// The first arch: time, s, and the arch.
    arch_first: Option<(f64, Arch)>,
    /// Largest arch height, m.
    arch_height_max: f64,
    /// Sums over arch samples of `v_y - v_y_below` and of the spin
    /// correlation (with its count).
    arch_lag_sum: f64,
    arch_spin_sum: f64,
    arch_spin_n: usize,
}

impl Contrast {
    /// Measures over `slices` for a pile initially in `[0, y_top]` m, of
    /// mean diameter `d0` m.
    pub fn new(slices: &Slices, y_top: f64, d0: f64) -> Self {
        Self {
            bands: CrackTracker::new(0.5 * d0),
            front: ActivityFront::new(slices, 0.0, y_top),
            arch_samples: 0,
            arch_first: None,
            arch_height_max: 0.0,
            arch_lag_sum: 0.0,
            arch_spin_sum: 0.0,
            arch_spin_n: 0,
        }
    }

    /// Measures one sample at `t` s (from `t > 0` on: at `t = 0` the
    /// activity window is empty): the disks `snap`, their activity by scene
    /// index, the packing fraction and `sigma_yy` (Pa) per slice; writes
    /// the sample's rows and returns the number of dilution bands and
    /// whether there is an arch.
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &mut self,
        t: f64,
        snap: &Snapshot,
        activity: &[u32],
        (pipe, slices, d0, spin_tol): (&Pipe, &Slices, f64, f64),
        phi: &[f64],
        sigma_yy: &[f64],
        bands_csv: &mut CsvOut,
        arch_csv: &mut CsvOut,
    ) -> Result<(usize, bool), CompareError> {
        if t <= 0.0 {
            return Ok((0, false));
        }
        let tm = t * 1e3;
        let bands = dilution_bands(snap, phi, slices, &BandParams::default());
        let ids = self.bands.update(t, &bands);
        for (b, id) in bands.iter().zip(ids) {
            bands_csv.row([
                num(tm),
                id.to_string(),
                num(b.y * 1e3),
                num(b.width * 1e3),
                b.disks_above.to_string(),
                b.disks_below.to_string(),
            ])?;
        }
        self.front.update(t, snap, activity);
        let arch = find_arch(
            snap,
            activity,
            pipe,
            slices,
            phi,
            sigma_yy,
            d0,
            spin_tol,
            &ArchParams::default(),
        );
        let nan = || num(f64::NAN);
        let found = (bands.len(), arch.is_some());
        match arch {
            Some(a) => {
                self.arch_samples += 1;
                self.arch_first.get_or_insert((t, a));
                self.arch_height_max = self.arch_height_max.max(a.y_hi - a.y_lo);
                self.arch_lag_sum += a.v_y - a.v_y_below;
                if let Some(s) = a.spin {
                    self.arch_spin_sum += s;
                    self.arch_spin_n += 1;
                }
                arch_csv.row([
                    num(tm),
                    "1".into(),
                    num(a.y_lo * 1e3),
                    num(a.y_hi * 1e3),
                    num(a.activity),
                    num(a.sigma_yy),
                    num(a.v_y),
                    num(a.v_y_below),
                    a.spin.map_or_else(nan, num),
                ])?;
            }
            None => arch_csv.row([
                num(tm),
                "0".into(),
                nan(),
                nan(),
                nan(),
                nan(),
                nan(),
                nan(),
                nan(),
            ])?,
        }
        Ok(found)
    }

    /// The summary fields.
    pub fn fields(&self) -> Vec<(String, String)> {
        let tracks = self.bands.tracks();
        let widest = tracks
            .iter()
            .max_by(|a, b| a.max_width.total_cmp(&b.max_width).then(b.id.cmp(&a.id)));
        let longest = tracks.iter().map(|t| t.lifetime()).fold(0.0, f64::max);
        let lived = self.bands.lasting(1e-3);
        let front = self.front.front();
        let opt = |x: Option<f64>| x.map_or_else(|| num(f64::NAN), num);
        let per_arch = |s: f64, n: usize| {
            if n > 0 {
                num(s / n as f64)
            } else {
                num(f64::NAN)
            }
        };
        vec![
            ("bands".into(), tracks.len().to_string()),
            ("bands_1ms".into(), lived.to_string()),
            ("band_longest_ms".into(), num(longest * 1e3)),
            (
                "band_widest_opening_mm".into(),
                opt(widest.map(|t| t.max_width * 1e3)),
            ),
            (
                "band_widest_y_mm".into(),
                opt(widest.map(|t| t.y_first * 1e3)),
            ),
            (
                "band_widest_t_ms".into(),
                opt(widest.map(|t| t.t_first * 1e3)),
            ),
            ("arch_samples".into(), self.arch_samples.to_string()),
            (
                "arch_first_ms".into(),
                opt(self.arch_first.map(|a| a.0 * 1e3)),
            ),
            (
                "arch_first_y_mm".into(),
                opt(self.arch_first.map(|a| 0.5 * (a.1.y_lo + a.1.y_hi) * 1e3)),
            ),
            ("arch_height_max_mm".into(), num(self.arch_height_max * 1e3)),
            (
                "arch_lag_m_s".into(),
                per_arch(self.arch_lag_sum, self.arch_samples),
            ),
            (
                "arch_spin".into(),
                per_arch(self.arch_spin_sum, self.arch_spin_n),
            ),
            ("front_y_mm".into(), opt(front.map(|f| f.y_start * 1e3))),
            ("front_t_ms".into(), opt(front.map(|f| f.t_start * 1e3))),
            ("front_speed_m_s".into(), opt(front.map(|f| f.speed))),
            ("front_reached".into(), opt(front.map(|f| f.reached))),
        ]
    }

    /// One line for people.
    pub fn text(&self) -> String {
        let tracks = self.bands.tracks();
        let lived = self.bands.lasting(1e-3);
        let arch = match self.arch_first {
            Some((t, a)) => format!(
                "dynamic arch in {} samples, first at {:.1} ms at y = {:.1} mm",
                self.arch_samples,
                t * 1e3,
                0.5 * (a.y_lo + a.y_hi) * 1e3
            ),
            None => "no dynamic arch".into(),
        };
        let front = match self.front.front() {
            Some(f) => format!(
                "activity front from y = {:.1} mm at {:.1} ms, {:.2} m/s",
                f.y_start * 1e3,
                f.t_start * 1e3,
                f.speed
            ),
            None => "no activity front".into(),
        };
        format!(
            "contrast: {} dilution bands ({} lived >= 1 ms); {arch}; {front}",
            tracks.len(),
            lived
        )
    }
}
