//! The checks of a pipe-fall run's parameters that the `--set` ranges
//! cannot make: combinations, and the sizes of the tables and pictures
//! the run would write (docs/output-formats.md, "Bounds and round trips").

use super::{PipeFallParams, Prep, WallKind};
use crate::error::CompareError;
use scene::packing::{MAX_WIDTH_D0, PHI0_MAX, PHI0_MIN};

/// The most slices a run's height profiles may have: the space-time
/// pictures draw a pixel row per slice at least, some 1 110 x 50 000
/// pixels at this bound (the paper's run has some 100 slices).
pub const MAX_SLICES: f64 = 5e4;

/// The most columns of the velocity profile and the crack detector (the
/// paper's run has 40).
pub const MAX_COLUMNS: f64 = 1e5;

/// The most values of one profile table (`packing.csv`, `stress.csv`):
/// samples times slices, some 200 MB of text (the paper's run has some
/// 1e4).
pub const MAX_TABLE_CELLS: f64 = 1e7;

/// The most pixels of a picture (Fig. 1): drawn supersampled 3 x 3, its
/// buffer holds 27 bytes a pixel, 2.7 GB at this bound (the paper's Fig. 1
/// has some 4.7e5 pixels).
pub const MAX_PIXELS: f64 = 1e8;

impl PipeFallParams {
    /// Checks what the `--set` ranges cannot: combinations.
    pub fn validate(&self) -> Result<(), CompareError> {
        let bad = |msg: String| Err(CompareError::Inconsistent(msg));
        crate::params::groups::check_pile(
            self.d0_mm,
            self.w0_mm,
            self.width_mm,
            " (diameters in [d0 - w0, d0 + w0] must stay positive and within a factor 3)",
        )?;
        crate::params::groups::check_schedule(self.sample_ms, self.t_end_ms, 1e6)?;
        if self.width_mm > MAX_WIDTH_D0 * self.d0_mm {
            return bad(format!(
                "width = {} mm must be at most {MAX_WIDTH_D0:e} d0 = {} mm (beyond, positions in the pipe cannot resolve the contact gap)",
                self.width_mm,
                MAX_WIDTH_D0 * self.d0_mm
            ));
        }
        self.check_sizes()?;
        if self.prep == Prep::Dynamic {
            if self.prep_window_ms < 10.0 * self.prep_rescale_ms {
                return bad(format!(
                    "prep_window = {} ms must be at least 10 prep_rescale = {} ms (a window's samples give its kinetic stress and its statistical error)",
                    self.prep_window_ms,
                    10.0 * self.prep_rescale_ms
                ));
            }
            let steps = self.prep_window_ms / self.prep_rescale_ms;
            if (steps - steps.round()).abs() > 1e-6 * steps {
                return bad(format!(
                    "prep_window = {} ms must be a whole number of prep_rescale = {} ms intervals",
                    self.prep_window_ms, self.prep_rescale_ms
                ));
            }
            if self.v_rms_m_s == 0.0 {
                return bad(
                    "prep = dynamic needs v_rms > 0 (the preparation holds sqrt(<v^2>) at v_rms); use prep = geometric for a pile at rest"
                        .into(),
                );
            }
            // A row holds floor(L / d0) disks (20 in the paper's 20.2 mm).
            let rows = self.n as f64 / (self.width_mm / self.d0_mm).floor().max(1.0);
            if rows < 5.0 {
                return bad(format!(
                    "prep = dynamic needs a pile of at least 5 rows (n = {} disks in rows of floor(width / d0) = {} make {rows:.2}), since the top 3 diameters are not counted and the rest must have slices to compare; use prep = geometric",
                    self.n,
                    (self.width_mm / self.d0_mm).floor().max(1.0)
                ));
            }
            if self.prep_max_ms < 3.0 * self.prep_window_ms {
                return bad(format!(
                    "prep_max = {} ms must be at least 3 prep_window = {} ms (stationarity is two agreeing comparisons of successive windows)",
                    self.prep_max_ms,
                    3.0 * self.prep_window_ms
                ));
            }
            if self.prep_max_ms / self.prep_rescale_ms > 1e7 {
                return bad(format!(
                    "prep_max / prep_rescale = {} rescalings, expected at most 1e7",
                    self.prep_max_ms / self.prep_rescale_ms
                ));
            }
        }
        if self.v_rms_m_s > 0.0 && self.n < 2 {
            return bad("v_rms > 0 needs n >= 2 (the net momentum is removed)".into());
        }
        if self.phi0 != 0.0 && self.phi0 < PHI0_MIN {
            return bad(format!(
                "phi0 = {} must be 0 (the relaxed pile) or in [{PHI0_MIN}, {PHI0_MAX}]",
                self.phi0
            ));
        }
        if self.wall == WallKind::Rough {
            if self.wall_w0_mm >= 0.5 * self.wall_d_mm {
                return bad(format!(
                    "wall_w0 = {} mm must be below wall_d / 2 = {} mm",
                    self.wall_w0_mm,
                    0.5 * self.wall_d_mm
                ));
            }
            let r_min = 0.5 * (self.wall_d_mm - self.wall_w0_mm);
            if self.wall_recess_mm >= r_min {
                return bad(format!(
                    "wall_recess = {} mm must be below the smallest wall-disk radius (wall_d - wall_w0) / 2 = {r_min} mm (every wall disk must stick out of the wall)",
                    self.wall_recess_mm
                ));
            }
            if self.wall_spacing_mm > 100.0 * self.wall_d_mm {
                return bad(format!(
                    "wall_spacing = {} mm must be at most 100 wall_d = {} mm",
                    self.wall_spacing_mm,
                    100.0 * self.wall_d_mm
                ));
            }
            let inset = self.wall_inset_mm();
            if self.width_mm < self.d0_mm + self.w0_mm + 2.0 * inset {
                return bad(format!(
                    "width = {} mm must be at least the largest diameter plus what the wall disks take, d0 + w0 + 2 (wall_d + wall_w0) / 2 - 2 wall_recess = {} mm",
                    self.width_mm,
                    self.d0_mm + self.w0_mm + 2.0 * inset
                ));
            }
        }
        Ok(())
    }

    /// The sizes of the run's tables and pictures, from the parameters
    /// alone, against the bounds of docs/output-formats.md, "Bounds and
    /// round trips": refused before anything is built.
    fn check_sizes(&self) -> Result<(), CompareError> {
        let too_big = |keys: &[&str], what: String, limit: f64| {
            let given: Vec<String> = keys
                .iter()
                .map(|k| format!("{k} = {}", self.key_value(k)))
                .collect();
            let verb = if keys.len() == 1 { "gives" } else { "give" };
            Err(CompareError::Inconsistent(format!(
                "{} {verb} {what}, expected at most {limit:e}",
                given.join(" and ")
            )))
        };
        let height = self.pile_height_estimate_mm();
        // The height profiles span the fall (to the outflow level at
        // most) and the pile, 2 d0 more at each end (the frame of the
        // run's slices, `Setup::new`).
        let span = height + self.framed_fall_mm() + 4.0 * self.d0_mm;
        let slices = (span / self.slice_mm).ceil();
        if slices > MAX_SLICES {
            return too_big(
                &["slice"],
                format!(
                    "some {slices:.3e} slices over the {span:.1} mm of the pile's height and fall"
                ),
                MAX_SLICES,
            );
        }
        let columns = (self.width_mm / self.column_mm).round();
        if columns > MAX_COLUMNS {
            return too_big(
                &["column"],
                format!("{columns:.3e} columns across width = {} mm", self.width_mm),
                MAX_COLUMNS,
            );
        }
        // Samples: every `sample`, the five panel times and the end.
        let samples = (self.t_end_ms / self.sample_ms).floor() + 7.0;
        let cells = samples * slices;
        if cells > MAX_TABLE_CELLS {
            return too_big(
                &["sample", "slice"],
                format!(
                    "profile tables of {samples} samples x {slices} slices = {cells:.3e} values"
                ),
                MAX_TABLE_CELLS,
            );
        }
        // Fig. 1: five panels of the pipe's width side by side, as high as
        // the pile and its fall (at most to the outflow level 50 mm below
        // the bottom) and a diameter, with margins, labels and legend.
        let ppm = self.px_per_mm;
        let drop = self.fall_mm().min(50.0);
        let fig_w = (5.0 * self.width_mm * ppm).round() + 124.0;
        let fig_h = ((height + drop + 2.0 * (self.d0_mm + self.w0_mm)) * ppm).round() + 122.0;
        if fig_w * fig_h > MAX_PIXELS {
            return too_big(
                &["px_per_mm"],
                format!(
                    "a Fig. 1 picture of some {fig_w} x {fig_h} = {:.3e} pixels (width = {} mm, a pile some {height:.1} mm high)",
                    fig_w * fig_h,
                    self.width_mm
                ),
                MAX_PIXELS,
            );
        }
        Ok(())
    }

    /// The value of a size-setting key, as said in messages.
    fn key_value(&self, key: &str) -> String {
        match key {
            "slice" => format!("{} mm", self.slice_mm),
            "column" => format!("{} mm", self.column_mm),
            "sample" => format!("{} ms", self.sample_ms),
            _ => format!("{} px/mm", self.px_per_mm),
        }
    }
}
