//! Walton's three-parameter collision rule (docs/model.md section 3): pure
//! functions from the pre-collision to the post-collision state.
//!
//! Pair `i, j` with unit normal `n` (from `j` towards `i`) and tangent
//! `t = (-n_y, n_x)`. Contact-point relative velocity
//! `v_c = (v_i - v_j) - (a_i w_i + a_j w_j) t`, split into
//! `v_n = (v_c.n) n` and `v_t = v_c - v_n`. With the reduced mass
//! `m_ij = m_i m_j / (m_i + m_j)` and `I = q m a^2` (`q` = [`Q_DISK`]):
//!
//! ```text
//! dP    = -m_ij (1 + eps) v_n - (q / (1 + q)) m_ij (1 + beta) v_t
//! v_i' = v_i + dP / m_i,            v_j' = v_j - dP / m_j
//! w_i' = w_i - (n x dP) / (q m_i a_i),   w_j' = w_j - (n x dP) / (q m_j a_j)
//! beta = min(beta0, -1 + mu (1 + eps) (1 + 1/q) |v_n| / |v_t|)   (Coulomb)
//! dE   = -(m_ij / 2) [(1 - eps^2) |v_n|^2 + (q / (1 + q)) (1 - beta^2) |v_t|^2]
//! ```
//!
//! so that `v_n' = -eps v_n` and `v_t' = -beta v_t`. A wall is the same rule
//! with `m_ij = m_i` and `a_j w_j = 0`, and the wall's own material. A pair
//! that is not approaching (`v_c.n >= 0`) is left unchanged.

use scene::{Material, Vec2, Q_DISK};

/// The state of one disk entering a collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Velocity, m/s.
    pub vel: Vec2,
    /// Spin (counter-clockwise positive), rad/s.
    pub spin: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Radius, m.
    pub radius: f64,
}

impl Body {
    /// Translational plus rotational kinetic energy, J (`I = q m a^2`).
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.vel.length_squared()
            + 0.5 * Q_DISK * self.mass * self.radius * self.radius * self.spin * self.spin
    }
}

/// What a collision did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Disk `i` after the collision.
    pub i: Body,
    /// Disk `j` after the collision (for a wall: unused, equal to `i`).
    pub j: Body,
    /// Momentum change of disk `i`, kg m/s (the partner gets `-impulse`).
    pub impulse: Vec2,
    /// Kinetic energy dissipated (closed form above), J, `>= 0`.
    pub energy_lost: f64,
    /// The tangential restitution used.
    pub beta: f64,
    /// Whether the contact slid (Coulomb limit reached, `beta < beta0`).
    pub sliding: bool,
    /// Normal contact velocity before, `v_c.n` (negative when approaching), m/s.
    pub vn: f64,
    /// Tangential contact velocity before, `v_c.t`, m/s.
    pub vt: f64,
}

/// The tangent `(-n_y, n_x)` of a unit normal.
#[inline]
pub fn tangent(n: Vec2) -> Vec2 {
    Vec2::new(-n.y, n.x)
}

/// Tangential restitution for normal and tangential contact speeds
/// `|v_n|`, `|v_t|`: `beta0` when sticking, the Coulomb value when sliding.
/// Returns `(beta, sliding)`.
#[inline]
pub fn tangential_restitution(m: &Material, vn_abs: f64, vt_abs: f64) -> (f64, bool) {
    m.tangential_restitution(vn_abs, vt_abs)
}

/// Energy dissipated by a collision (docs/model.md section 3), J.
#[inline]
pub fn energy_loss(m_ij: f64, eps: f64, beta: f64, vn: f64, vt: f64) -> f64 {
    0.5 * m_ij
        * ((1.0 - eps * eps) * vn * vn + Q_DISK / (1.0 + Q_DISK) * (1.0 - beta * beta) * vt * vt)
}

/// Impulse on `i` given the reduced mass and contact velocities.
#[inline]
fn impulse(m_ij: f64, m: &Material, n: Vec2, vn: f64, vt: f64) -> (Vec2, f64, bool, f64) {
    let (beta, sliding) = tangential_restitution(m, vn.abs(), vt.abs());
    let t = tangent(n);
    let dp =
        -m_ij * (1.0 + m.eps) * vn * n - Q_DISK / (1.0 + Q_DISK) * m_ij * (1.0 + beta) * vt * t;
    (dp, beta, sliding, energy_loss(m_ij, m.eps, beta, vn, vt))
}

/// `n x dP`, the z component.
#[inline]
fn cross(n: Vec2, p: Vec2) -> f64 {
    n.x * p.y - n.y * p.x
}

/// A pair collision. `n` is the unit normal from `j` towards `i`.
#[inline]
pub fn pair(n: Vec2, i: &Body, j: &Body, m: &Material) -> Outcome {
    let t = tangent(n);
    let vc = (i.vel - j.vel) - (i.radius * i.spin + j.radius * j.spin) * t;
    let (vn, vt) = (vc.dot(n), vc.dot(t));
    if vn >= 0.0 {
        return unchanged(i, j, vn, vt, m.beta0);
    }
    let m_ij = i.mass * j.mass / (i.mass + j.mass);
    let (dp, beta, sliding, de) = impulse(m_ij, m, n, vn, vt);
    let nxp = cross(n, dp);
    Outcome {
        i: Body {
            vel: i.vel + dp / i.mass,
            spin: i.spin - nxp / (Q_DISK * i.mass * i.radius),
            ..*i
        },
        j: Body {
            vel: j.vel - dp / j.mass,
            spin: j.spin - nxp / (Q_DISK * j.mass * j.radius),
            ..*j
        },
        impulse: dp,
        energy_lost: de,
        beta,
        sliding,
        vn,
        vt,
    }
}

/// A wall collision. `n` is the wall's unit normal (pointing into the
/// domain, towards the disk); `m` is the wall's material.
pub fn wall(n: Vec2, i: &Body, m: &Material) -> Outcome {
    let t = tangent(n);
    let vc = i.vel - i.radius * i.spin * t;
    let (vn, vt) = (vc.dot(n), vc.dot(t));
    if vn >= 0.0 {
        return unchanged(i, i, vn, vt, m.beta0);
    }
    let (dp, beta, sliding, de) = impulse(i.mass, m, n, vn, vt);
    let after = Body {
        vel: i.vel + dp / i.mass,
        spin: i.spin - cross(n, dp) / (Q_DISK * i.mass * i.radius),
        ..*i
    };
    Outcome {
        i: after,
        j: after,
        impulse: dp,
        energy_lost: de,
        beta,
        sliding,
        vn,
        vt,
    }
}

fn unchanged(i: &Body, j: &Body, vn: f64, vt: f64, beta0: f64) -> Outcome {
    Outcome {
        i: *i,
        j: *j,
        impulse: Vec2::ZERO,
        energy_lost: 0.0,
        beta: beta0,
        sliding: false,
        vn,
        vt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(vx: f64, vy: f64, spin: f64, mass: f64, radius: f64) -> Body {
        Body {
            vel: Vec2::new(vx, vy),
            spin,
            mass,
            radius,
        }
    }

    #[test]
    fn head_on_equal_elastic_swaps_velocities() {
        let a = body(-1.0, 0.0, 0.0, 1.0, 1.0);
        let b = body(1.0, 0.0, 0.0, 1.0, 1.0);
        let o = pair(Vec2::X, &a, &b, &Material::ELASTIC_SMOOTH);
        // Exact in binary arithmetic: m_ij = 1/2, dP = 2.
        assert_eq!(o.i.vel, Vec2::new(1.0, 0.0));
        assert_eq!(o.j.vel, Vec2::new(-1.0, 0.0));
        assert_eq!(o.energy_lost, 0.0);
    }

    #[test]
    fn separating_pair_is_unchanged() {
        let a = body(1.0, 0.0, 3.0, 1.0, 1.0);
        let b = body(-1.0, 0.0, 0.0, 1.0, 1.0);
        let o = pair(Vec2::X, &a, &b, &Material::default());
        assert_eq!(o.i, a);
        assert_eq!(o.j, b);
        assert_eq!(o.impulse, Vec2::ZERO);
    }

    #[test]
    fn sticking_threshold_of_physics_md() {
        // tan psi <= mu (1 + eps) (1 + 1/q) / (1 + beta0) sticks.
        let m = Material::new(0.9, 0.2, 0.4);
        let tan_crit = m.mu * (1.0 + m.eps) * 3.0 / (1.0 + m.beta0);
        let (b, s) = tangential_restitution(&m, 1.0, 0.99 * tan_crit);
        assert!(!s && b == m.beta0);
        let (b, s) = tangential_restitution(&m, 1.0, 1.01 * tan_crit);
        assert!(s && b < m.beta0);
    }
}
