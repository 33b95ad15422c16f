//! The measures of the monodisperse contrast at every sample of a
//! pipe-fall run ([`crate::observables::arch`]): dilution bands and their
//! tracks, the dynamic arch, the activity front; their tables (`bands.csv`,
//! `arch.csv`) and summary fields. The recorder of these measures
//! ([`super`]).

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::observables::arch::{
    dilution_bands, find_arch, ActivityFront, Arch, ArchParams, BandParams,
};
use crate::observables::cracks::CrackTracker;
use crate::observables::profile::Slices;
use crate::output::{num, CsvOut};
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::PipeFallResult;
use serde::{Deserialize, Serialize};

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

    /// Counts the arch found at `t` s, if any, into the run's arch
    /// statistics and writes its row (NaN without one) into `csv`.
    fn record_arch(
        &mut self,
        t: f64,
        arch: Option<Arch>,
        csv: &mut CsvOut,
    ) -> Result<(), CompareError> {
        let tm = t * 1e3;
        let nan = || num(f64::NAN);
        match arch {
            Some(a) => {
                self.arch_samples += 1;
                self.arch_first.get_or_insert((t, a));
                self.arch_height_max = self.arch_height_max.max(a.y_hi - a.y_lo);
                self.arch_lag_sum += a.v_y - a.v_y_below;
                if let Some(spin) = a.spin {
                    self.arch_spin_sum += spin;
                    self.arch_spin_n += 1;
                }
                csv.row([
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
            None => csv.row([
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
        Ok(())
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

impl Recorder for Contrast {
    /// Measures one sample from `t > 0` on (at `t = 0` the activity
    /// window is empty), over the packing fraction and `sigma_yy` per
    /// slice measured before it; writes the sample's rows and leaves the
    /// number of dilution bands and whether there is an arch.
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        let (t, snap, activity) = (s.t, s.snap, s.activity);
        if t <= 0.0 {
            return Ok(());
        }
        let (pipe, slices, d0) = (&s.setup.pipe, &s.setup.slices, s.setup.d0);
        let (phi, sigma_yy) = (&m.phi, &m.sigma_yy);
        // `t_ms` from the time in seconds, as these tables write it (it
        // may differ from the schedule's in the last digit).
        let tm = t * 1e3;
        let bands = dilution_bands(snap, phi, slices, &BandParams::default());
        let ids = self.bands.update(t, &bands);
        for (b, id) in bands.iter().zip(ids) {
            tables.bands.row([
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
            s.p.spin_tol,
            &ArchParams::default(),
        );
        (m.bands, m.arch) = (bands.len(), arch.is_some());
        self.record_arch(t, arch, &mut tables.arch)
    }

    fn finish(&self, _end: &End<'_>, result: &mut PipeFallResult) -> Result<(), CompareError> {
        result.contrast = (self.fields(), self.text());
        Ok(())
    }
}
