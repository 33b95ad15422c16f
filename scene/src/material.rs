//! Materials of Walton's three-parameter collision model (docs/model.md section 3).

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
