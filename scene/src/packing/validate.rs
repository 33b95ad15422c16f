//! The pipe packing's parameter checks: every key's range, named in the
//! error with the value and what was expected.

use super::*;
use crate::error::validate_material;

pub(super) fn param(
    key: &'static str,
    value: impl ToString,
    expected: impl Into<String>,
) -> PackingError {
    PackingError::Param {
        key,
        value: value.to_string(),
        expected: expected.into(),
    }
}

impl PipePacking {
    /// Checks every parameter and returns the first one out of range, naming
    /// the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), PackingError> {
        if self.n == 0 || self.n > MAX_DISKS {
            return Err(param("n", self.n, format!("1 <= n <= {MAX_DISKS}")));
        }
        if !(self.d0_m.is_finite() && self.d0_m > 0.0) {
            return Err(param("d0_m", self.d0_m, "a finite d0_m > 0"));
        }
        if !(self.w0_m.is_finite() && self.w0_m >= 0.0 && self.w0_m < 0.5 * self.d0_m) {
            return Err(param(
                "w0_m",
                self.w0_m,
                format!("0 <= w0_m < d0_m / 2 = {}", 0.5 * self.d0_m),
            ));
        }
        let d_max = self.d0_m + self.w0_m;
        if !(self.width_m.is_finite() && self.width_m >= d_max) {
            return Err(param(
                "width_m",
                self.width_m,
                format!("width_m >= d0_m + w0_m = {d_max} (the largest diameter)"),
            ));
        }
        if self.width_m > MAX_WIDTH_D0 * self.d0_m {
            return Err(param(
                "width_m",
                self.width_m,
                format!(
                    "width_m <= {MAX_WIDTH_D0:e} d0_m = {}",
                    MAX_WIDTH_D0 * self.d0_m
                ),
            ));
        }
        if !(self.v_rms_m_s.is_finite() && self.v_rms_m_s >= 0.0) {
            return Err(param(
                "v_rms_m_s",
                self.v_rms_m_s,
                "a finite v_rms_m_s >= 0",
            ));
        }
        if self.v_rms_m_s > 0.0 && self.n < 2 {
            return Err(param(
                "n",
                self.n,
                "n >= 2 when v_rms_m_s > 0 (one disk cannot move with zero total momentum)",
            ));
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 > 0.0) {
            return Err(param(
                "density_kg_m3",
                self.density_kg_m3,
                "a finite density_kg_m3 > 0",
            ));
        }
        if !(self.outflow_depth_m.is_finite() && self.outflow_depth_m > 0.0) {
            return Err(param(
                "outflow_depth_m",
                self.outflow_depth_m,
                "a finite outflow_depth_m > 0",
            ));
        }
        if !(self.headroom_m.is_finite() && self.headroom_m >= 0.0) {
            return Err(param(
                "headroom_m",
                self.headroom_m,
                "a finite headroom_m >= 0",
            ));
        }
        if let Some(r) = &self.rough {
            r.validate()?;
        }
        if let Some(phi0) = self.phi0 {
            if !(phi0.is_finite() && (PHI0_MIN..=PHI0_MAX).contains(&phi0)) {
                return Err(param(
                    "phi0",
                    phi0,
                    format!("{PHI0_MIN} <= phi0 <= {PHI0_MAX}"),
                ));
            }
        }
        for (key, m) in [
            ("disk_material", &self.disk_material),
            ("wall_material", &self.wall_material),
            ("bottom_material", &self.bottom_material),
        ] {
            validate_material(&|| format!("packing parameter {key}"), m)
                .map_err(|source| PackingError::Material { key, source })?;
        }
        Ok(())
    }
}
