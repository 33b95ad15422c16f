//! Materials of Walton's three-parameter collision model (docs/model.md section 3).

use crate::Q_DISK;
use serde::{Deserialize, Serialize};

/// The collision parameters of a contact: normal restitution `eps`, Coulomb
/// friction `mu` and maximum tangential restitution `beta0`.
///
/// Default: the seed paper's Fig. 1 disk-disk values `eps = 0.98`,
/// `mu = 0.5`, `beta0 = 0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Coefficient of normal restitution, in `[0, 1]` (1: elastic). Default 0.98.
    pub eps: f64,
    /// Coefficient of Coulomb friction, `>= 0`. Default 0.5.
    pub mu: f64,
    /// Maximum coefficient of tangential restitution, in `[-1, 1]`
    /// (-1: smooth, +1: perfectly rough). Default 0.5.
    pub beta0: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            eps: 0.98,
            mu: 0.5,
            beta0: 0.5,
        }
    }
}

impl Material {
    /// A material from its three parameters.
    pub const fn new(eps: f64, mu: f64, beta0: f64) -> Self {
        Self { eps, mu, beta0 }
    }

    /// Elastic and smooth: `eps = 1`, `mu = 0`, `beta0 = -1`. Conserves energy.
    pub const ELASTIC_SMOOTH: Material = Material::new(1.0, 0.0, -1.0);

    /// The seed paper's Fig. 1 wall material: `eps_w = 0.99`, `mu_w = 10`,
    /// `beta0_w = 0.5`.
    pub const FIG1_WALL: Material = Material::new(0.99, 10.0, 0.5);
}

/// A material parameter outside its range: which one, its value and the
/// allowed range in words (see [`Material::check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialFault {
    /// "eps", "mu" or "beta0".
    pub param: &'static str,
    /// The value found.
    pub value: f64,
    /// The allowed range, in words.
    pub expected: &'static str,
}

impl Material {
    /// Checks the ranges of Walton's model (docs/model.md section 3):
    /// `0 <= eps <= 1`, a finite `mu >= 0`, `-1 <= beta0 <= 1`; the first
    /// parameter outside its range is reported. Every engine checks its
    /// materials with this.
    pub fn check(&self) -> Result<(), MaterialFault> {
        let fault = |param, value, expected| {
            Err(MaterialFault {
                param,
                value,
                expected,
            })
        };
        if !(0.0..=1.0).contains(&self.eps) {
            return fault("eps", self.eps, "0 <= eps <= 1");
        }
        if !(self.mu >= 0.0 && self.mu.is_finite()) {
            return fault("mu", self.mu, "a finite mu >= 0");
        }
        if !(-1.0..=1.0).contains(&self.beta0) {
            return fault("beta0", self.beta0, "-1 <= beta0 <= 1");
        }
        Ok(())
    }

    /// Walton's tangential restitution (docs/model.md section 3) for
    /// normal and tangential contact speeds `|v_n|`, `|v_t|`:
    /// `beta = min(beta0, -1 + mu (1 + eps) (1 + 1/q) |v_n| / |v_t|)`,
    /// `beta0` when sticking, the Coulomb value when sliding. Returns
    /// `(beta, sliding)`; `|v_t| = 0` sticks. Called with `|v_n| = 1` and
    /// `|v_t| = tan psi` it is the prediction at impact angle `psi`.
    #[inline]
    pub fn tangential_restitution(&self, vn_abs: f64, vt_abs: f64) -> (f64, bool) {
        if vt_abs == 0.0 {
            return (self.beta0, false);
        }
        let coulomb = -1.0 + self.mu * (1.0 + self.eps) * (1.0 + 1.0 / Q_DISK) * vn_abs / vt_abs;
        if coulomb < self.beta0 {
            (coulomb, true)
        } else {
            (self.beta0, false)
        }
    }

    /// The largest `tan psi = |v_t| / |v_n|` at which a contact still
    /// sticks (docs/model.md section 3):
    /// `mu (1 + eps) (1 + 1/q) / (1 + beta0)`.
    pub fn stick_tan_psi(&self) -> f64 {
        self.mu * (1.0 + self.eps) * (1.0 + 1.0 / Q_DISK) / (1.0 + self.beta0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_names_the_first_parameter_out_of_range() {
        assert_eq!(Material::default().check(), Ok(()));
        assert_eq!(Material::ELASTIC_SMOOTH.check(), Ok(()));
        let f = Material::new(1.5, -1.0, 2.0).check().unwrap_err();
        assert_eq!(
            (f.param, f.value, f.expected),
            ("eps", 1.5, "0 <= eps <= 1")
        );
        let f = Material::new(0.5, f64::INFINITY, 0.0).check().unwrap_err();
        assert_eq!(f.param, "mu");
        let f = Material::new(0.5, 0.1, -1.5).check().unwrap_err();
        assert_eq!((f.param, f.expected), ("beta0", "-1 <= beta0 <= 1"));
        assert_eq!(
            Material::new(f64::NAN, 0.1, 0.0).check().unwrap_err().param,
            "eps"
        );
    }

    #[test]
    fn sticking_up_to_the_threshold_and_sliding_beyond() {
        let m = Material::default();
        let tan_stick = m.stick_tan_psi();
        // 1 + 1/q = 3 for disks (q = 1/2): the threshold of docs/model.md section 3.
        assert_eq!(tan_stick, m.mu * (1.0 + m.eps) * 3.0 / (1.0 + m.beta0));
        let (b, s) = m.tangential_restitution(1.0, 0.99 * tan_stick);
        assert!(!s && b == m.beta0);
        let (b, s) = m.tangential_restitution(1.0, 1.01 * tan_stick);
        assert!(s && b < m.beta0);
        // At the threshold the Coulomb value is beta0 itself.
        let at = -1.0 + m.mu * (1.0 + m.eps) * 3.0 / tan_stick;
        assert!((at - m.beta0).abs() < 1e-15);
        assert_eq!(m.tangential_restitution(1.0, 0.0), (m.beta0, false));
    }
}
