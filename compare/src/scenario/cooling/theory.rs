//! Mean-field theory of the homogeneous cooling of rough disks: the
//! analytic curves of the cooling scenario.
//!
//! Assumptions (the homogeneous cooling state of Haff, J. Fluid Mech. 134,
//! 401 (1983), and of Luding, Huthmann, McNamara, Zippelius, PRE 58, 3416
//! (1998)): a spatially homogeneous gas of equal disks (diameter `sigma`,
//! mass `m`, `I = q m a^2`), velocities and spins Maxwellian and
//! uncorrelated (molecular chaos), with a translational temperature
//! `T_tr = m <v^2> / 2` (two degrees of freedom, `E_tr = N T_tr`) and a
//! rotational one `T_rot = I <w^2>` (one degree of freedom,
//! `E_rot = N T_rot / 2`), both in J per unit length of cylinder; the
//! Enskog factor `g(sigma)` corrects the collision rate for density.
//!
//! **Collision frequency** per particle in 2D (Enskog):
//! `f = 2 sqrt(pi) n sigma g(sigma) sqrt(T_tr / m)`, with `n = N / V` and
//! Henderson's contact value `g(sigma) = (1 - 7 nu / 16) / (1 - nu)^2`
//! (D. Henderson, Mol. Phys. 30, 971 (1975)) at area fraction `nu`.
//! The mean number of collisions a particle has had, `tau = 2 C / N` for
//! `C` collisions in all, grows as `d tau / dt = f`.
//!
//! **Energy changes per collision.** With the contact-point velocity split
//! into `u_n` (normal) and `v_t` (tangential), `u_t` the tangential relative
//! velocity of the centres and `eta = q (1 + beta) / (2 (1 + q))`, Walton's
//! rule (docs/model.md section 3) changes the pair's translational and
//! rotational energies by
//!
//! ```text
//! dE_tr  = -(m/4) (1 - eps^2) u_n^2 - m eta v_t u_t + m eta^2 v_t^2
//! dE_rot =  m eta v_t (u_t - v_t) + m eta^2 v_t^2 / q
//! ```
//!
//! (their sum is docs/model.md's `dE`). Averaged over collisions (weight
//! `|u_n|` for approaching pairs, so `<u_n^2> = 4 T_tr / m`; `u_t` and the
//! spins Gaussian), `dT_tr / d tau = <dE_tr> / 2` and
//! `dT_rot / d tau = <dE_rot>`.
//!
//! **Constant `beta`** (`mu` large enough that every collision sticks):
//!
//! ```text
//! dT_tr  / d tau = (1/2) [ -(1 - eps^2 + 2 eta (1 - eta)) T_tr + (2 eta^2 / q) T_rot ]
//! dT_rot / d tau = (2 eta^2 / q) T_tr - (2 eta / q) (1 - eta / q) T_rot
//! ```
//!
//! the two-temperature form of Luding et al. (1998) and of Huthmann and
//! Zippelius (PRE 56, R6275 (1997)), derived here for disks (one tangential
//! direction, one rotational degree of freedom). With `dt = d tau / f` it
//! is the coupled pair `dT_tr/dt = G sqrt(T_tr) [-A T_tr + B T_rot]`,
//! `dT_rot/dt = 2 G sqrt(T_tr) [B T_tr - C T_rot]` with
//! `A = (1 - eps^2)/2 + eta (1 - eta)`, `B = eta^2 / q`,
//! `C = (eta / q)(1 - eta / q)`, `G = 2 sqrt(pi) n sigma g / sqrt(m)`.
//! Both temperatures then decay like `t^-2` at a fixed ratio.
//!
//! **Smooth disks** (`mu = 0` or `beta0 = -1`, `eta = 0`): Haff's law,
//! `T_tr(t) = T0 / (1 + t / t0)^2` with `t0 = 4 / ((1 - eps^2) f0)`, `f0` the
//! Enskog frequency at `T0`; against collisions,
//! `T_tr = T0 exp(-(1 - eps^2) tau / 2)`.
//!
//! **Coulomb friction** (the general case, what the engines do): `beta`
//! depends on the impact, `beta = min(beta0, -1 + mu (1 + eps)(1 + 1/q) k)`
//! with `k = |u_n| / |v_t|`, so `eta = eta0` when the contact sticks
//! (`k >= k* = (1 + beta0) / (mu (1 + eps)(1 + 1/q))`) and
//! `eta = mu (1 + eps) k / 2` when it slides. The averages of `eta v_t^2`
//! and `eta^2 v_t^2` are then integrals over the collision-weighted
//! Gaussian of `(|u_n|, v_t)`; in polar coordinates of the reduced
//! variables the stick/slip boundary is a ray, the radial integral is
//! common to all terms, and what is left are integrals of trigonometric
//! polynomials, in closed form below. This is the 2D form of the
//! mean-field theory of Herbst, Huthmann and Zippelius (Granular Matter 2,
//! 211 (2000)) for Walton's model. It reduces to the constant-`beta` form
//! for `mu -> inf` and to Haff's law for `mu = 0`.
//!
//! **Pressure** (collisional transfer, Enskog): the tangential impulse does
//! not enter the virial, so `P = n T_tr [1 + (1 + eps) nu g(sigma)]`; at
//! `eps = 1` the Henderson equation of state
//! `P / (n T) = (1 + nu^2 / 8) / (1 - nu)^2`.

use std::f64::consts::{FRAC_PI_2, PI};

/// Henderson's contact value of the pair correlation of hard disks at area
/// fraction `nu`: `g(sigma) = (1 - 7 nu / 16) / (1 - nu)^2`.
pub fn g_contact(nu: f64) -> f64 {
    (1.0 - 7.0 * nu / 16.0) / ((1.0 - nu) * (1.0 - nu))
}

/// The Enskog pressure factor `P / (n T_tr) = 1 + (1 + eps) nu g(sigma)`.
/// At `eps = 1` it is Henderson's `(1 + nu^2 / 8) / (1 - nu)^2`.
pub fn pressure_factor(nu: f64, eps: f64) -> f64 {
    1.0 + (1.0 + eps) * nu * g_contact(nu)
}

/// The gas the theory describes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    /// Number density `n = N / V`, 1/m^2.
    pub n: f64,
    /// Diameter `sigma`, m.
    pub sigma: f64,
    /// Mass `m`, kg (per unit length).
    pub mass: f64,
    /// Area fraction `nu = n pi sigma^2 / 4`.
    pub nu: f64,
    /// Moment-of-inertia factor `q` (`I = q m a^2`).
    pub q: f64,
    /// Normal restitution `eps`.
    pub eps: f64,
    /// Coulomb friction `mu` (`f64::INFINITY`: every collision sticks).
    pub mu: f64,
    /// Maximum tangential restitution `beta0`.
    pub beta0: f64,
}

/// Temperatures `(T_tr, T_rot)`, J/m.
pub type Temps = (f64, f64);

impl Gas {
    /// Enskog collision frequency per particle at translational temperature
    /// `t_tr`: `2 sqrt(pi) n sigma g(sigma) sqrt(T_tr / m)`, 1/s.
    pub fn collision_frequency(&self, t_tr: f64) -> f64 {
        2.0 * PI.sqrt()
            * self.n
            * self.sigma
            * g_contact(self.nu)
            * (t_tr.max(0.0) / self.mass).sqrt()
    }

    /// `eta = q (1 + beta) / (2 (1 + q))` of a sticking contact.
    pub fn eta0(&self) -> f64 {
        self.q * (1.0 + self.beta0) / (2.0 * (1.0 + self.q))
    }

    /// Haff's time `t0 = 4 / ((1 - eps^2) f0)` for smooth disks at `T0`, s
    /// (infinite for `eps = 1`).
    pub fn haff_t0(&self, t0_tr: f64) -> f64 {
        4.0 / ((1.0 - self.eps * self.eps) * self.collision_frequency(t0_tr))
    }

    /// `(dT_tr / d tau, dT_rot / d tau)`: the change of the temperatures per
    /// collision per particle (module docs), J/m.
    pub fn rates_per_collision(&self, (t_tr, t_rot): Temps) -> Temps {
        let (t_tr, t_rot) = (t_tr.max(0.0), t_rot.max(0.0));
        let m = self.mass;
        let q = self.q;
        if t_tr + t_rot <= 0.0 {
            return (0.0, 0.0);
        }
        // Reduced variables: u_n = s_n x (x Rayleigh), v_t = s_t y (y normal).
        let sn2 = 2.0 * t_tr / m;
        let st2 = sn2 + 2.0 * t_rot / (q * m);
        let (sn, st) = (sn2.sqrt(), st2.sqrt());
        let rho = if st2 > 0.0 { sn2 / st2 } else { 1.0 };
        let eta0 = self.eta0();
        // Stick for tan(theta) = |y| / x <= lambda = s_n / (s_t k*).
        let slide_coef = self.mu * (1.0 + self.eps) * (1.0 + 1.0 / q);
        let theta_star = if eta0 <= 0.0 || self.mu.is_infinite() {
            // beta0 = -1: eta = 0 everywhere (stick and slide alike, for the
            // slip law starts at -1); mu = inf: all stick.
            FRAC_PI_2
        } else if slide_coef <= 0.0 {
            0.0
        } else {
            let k_star = (1.0 + self.beta0) / slide_coef;
            (sn / (st * k_star)).atan()
        };
        let c = self.mu * (1.0 + self.eps) / 2.0;
        let c = if c.is_finite() { c } else { 0.0 };
        // <r^2 h(theta)> = 3 int cos(theta) h(theta) d theta (module docs).
        let i_yy = |a: f64, b: f64| (b.sin().powi(3) - a.sin().powi(3)) / 3.0;
        let i_xy = |a: f64, b: f64| (a.cos().powi(3) - b.cos().powi(3)) / 3.0;
        let i_xx =
            |a: f64, b: f64| (b.sin() - b.sin().powi(3) / 3.0) - (a.sin() - a.sin().powi(3) / 3.0);
        let stick_yy = 3.0 * i_yy(0.0, theta_star);
        let slide_xy = 3.0 * i_xy(theta_star, FRAC_PI_2);
        let slide_xx = 3.0 * i_xx(theta_star, FRAC_PI_2);
        let eta_vt2 = st2 * eta0 * stick_yy + c * sn * st * slide_xy;
        let eta2_vt2 = st2 * eta0 * eta0 * stick_yy + c * c * sn2 * slide_xx;
        let de_tr =
            -(m / 4.0) * (1.0 - self.eps * self.eps) * 2.0 * sn2 + m * (eta2_vt2 - rho * eta_vt2);
        let de_rot = m * (eta2_vt2 / q - (1.0 - rho) * eta_vt2);
        (0.5 * de_tr, de_rot)
    }

    /// `(dT_tr / dt, dT_rot / dt)`, J/(m s).
    pub fn rates_per_time(&self, temps: Temps) -> Temps {
        let f = self.collision_frequency(temps.0);
        let (a, b) = self.rates_per_collision(temps);
        (f * a, f * b)
    }

    /// The temperatures and collisions per particle `(T_tr, T_rot, tau)`
    /// at each of `times` (s, ascending, from `t = 0`), from `start` at
    /// `t = 0`: classical Runge-Kutta on [`Self::rates_per_time`] and
    /// `d tau / dt = f`, with at least `substeps` steps per output interval
    /// and steps no longer than a twentieth of the current collision time
    /// `1 / f`.
    pub fn cool_in_time(&self, start: Temps, times: &[f64], substeps: usize) -> Vec<[f64; 3]> {
        integrate(
            [start.0, start.1, 0.0],
            times,
            substeps,
            |s| {
                let f = self.collision_frequency(s[0]);
                let (a, b) = self.rates_per_collision((s[0], s[1]));
                [f * a, f * b, f]
            },
            |s| 0.05 / self.collision_frequency(s[0]).max(1e-300),
        )
    }

    /// The temperatures and the time `(T_tr, T_rot, t)` at each of `taus`
    /// (collisions per particle, ascending, from 0), from `start`:
    /// Runge-Kutta on [`Self::rates_per_collision`] and `dt / d tau = 1 / f`,
    /// steps of at most 0.05 collisions.
    pub fn cool_in_collisions(&self, start: Temps, taus: &[f64], substeps: usize) -> Vec<[f64; 3]> {
        integrate(
            [start.0, start.1, 0.0],
            taus,
            substeps,
            |s| {
                let (a, b) = self.rates_per_collision((s[0], s[1]));
                [a, b, 1.0 / self.collision_frequency(s[0]).max(1e-300)]
            },
            |_| 0.05,
        )
    }

    /// Haff's law for smooth disks, `T0 / (1 + t / t0)^2`, J/m.
    pub fn haff(&self, t0_tr: f64, t: f64) -> f64 {
        let t0 = self.haff_t0(t0_tr);
        t0_tr / (1.0 + t / t0).powi(2)
    }
}

/// Classical Runge-Kutta from `start` at `x = 0` through the ascending
/// output points `xs` (values `<= 0` give the start state), with at least
/// `substeps` steps per output interval and steps no longer than
/// `max_step(state)`.
fn integrate(
    start: [f64; 3],
    xs: &[f64],
    substeps: usize,
    rate: impl Fn([f64; 3]) -> [f64; 3],
    max_step: impl Fn([f64; 3]) -> f64,
) -> Vec<[f64; 3]> {
    let axpy =
        |s: [f64; 3], h: f64, k: [f64; 3]| [s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2]];
    let mut out = Vec::with_capacity(xs.len());
    let mut s = start;
    let mut x = 0.0;
    for &target in xs {
        let span = target - x;
        if span > 0.0 {
            let mut left = span;
            while left > 0.0 {
                let h = (span / substeps.max(1) as f64).min(max_step(s)).min(left);
                let k1 = rate(s);
                let k2 = rate(axpy(s, 0.5 * h, k1));
                let k3 = rate(axpy(s, 0.5 * h, k2));
                let k4 = rate(axpy(s, h, k3));
                for c in 0..3 {
                    s[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
                }
                left -= h;
                if left < 1e-12 * span {
                    left = 0.0;
                }
            }
            x = target;
        }
        out.push(s);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gas(eps: f64, mu: f64, beta0: f64) -> Gas {
        Gas {
            n: 3e5,
            sigma: 1e-3,
            mass: 2e-3,
            nu: 0.25,
            q: 0.5,
            eps,
            mu,
            beta0,
        }
    }

    #[test]
    fn constant_beta_matches_the_two_temperature_form() {
        // mu = inf: every contact sticks; the rates are the closed form of
        // the module docs, to round-off.
        for (eps, beta0) in [(0.9, 0.5), (0.7, -0.3), (1.0, 1.0), (0.95, 0.0)] {
            let g = gas(eps, f64::INFINITY, beta0);
            let (q, eta) = (g.q, g.eta0());
            for (t, r) in [(1.0, 0.0), (1.0, 0.7), (0.3, 2.0)] {
                let (a, b) = g.rates_per_collision((t, r));
                let ea = 0.5
                    * (-(1.0 - eps * eps + 2.0 * eta * (1.0 - eta)) * t + 2.0 * eta * eta / q * r);
                let eb = 2.0 * eta * eta / q * t - 2.0 * eta / q * (1.0 - eta / q) * r;
                assert!(
                    (a - ea).abs() < 1e-14 && (b - eb).abs() < 1e-14,
                    "{a} {ea} {b} {eb}"
                );
            }
        }
        // Perfectly rough and elastic: no dissipation, E = N (T_tr + T_rot / 2).
        let (a, b) = gas(1.0, f64::INFINITY, 1.0).rates_per_collision((1.0, 0.3));
        assert!((a + 0.5 * b).abs() < 1e-15);
        // A very large mu approaches it (only grazing impacts slide).
        let (a, b) = gas(0.9, 1e8, 0.5).rates_per_collision((1.0, 0.4));
        let (ea, eb) = gas(0.9, f64::INFINITY, 0.5).rates_per_collision((1.0, 0.4));
        assert!((a - ea).abs() < 1e-6 && (b - eb).abs() < 1e-6);
    }

    #[test]
    fn coulomb_rates_match_a_direct_quadrature() {
        // The polar closed form against a midpoint rule over the
        // collision-weighted (u_n, v_t) plane with Walton's beta. Grid
        // 0.004 wide out to 9 standard deviations: its error is ~1e-5 of the
        // rates (the kink at the stick/slip ray is first order in the cell
        // size).
        let g = gas(0.9, 0.3, 0.5);
        let (t_tr, t_rot) = (1.0, 0.6);
        let (m, q) = (g.mass, g.q);
        let sn = (2.0 * t_tr / m).sqrt();
        let su2 = 2.0 * t_tr / m;
        let sw2 = 2.0 * t_rot / (q * m);
        let st = (su2 + sw2).sqrt();
        let rho = su2 / (su2 + sw2);
        let h: f64 = 0.004;
        let (mut e_tr, mut e_rot, mut w) = (0.0, 0.0, 0.0);
        let mut x: f64 = 0.5 * h;
        while x < 9.0 {
            let mut y: f64 = 0.5 * h;
            while y < 9.0 {
                let weight = 2.0 * x * (-0.5 * x * x).exp() * (-0.5 * y * y).exp()
                    / (2.0 * PI).sqrt()
                    * h
                    * h;
                let (un, vt) = (sn * x, st * y);
                let beta = g
                    .beta0
                    .min(-1.0 + g.mu * (1.0 + g.eps) * (1.0 + 1.0 / q) * un / vt);
                let eta = q * (1.0 + beta) / (2.0 * (1.0 + q));
                e_tr += weight
                    * (-(m / 4.0) * (1.0 - g.eps * g.eps) * un * un
                        + m * eta * (eta - rho) * vt * vt);
                e_rot += weight * m * eta * (eta / q - (1.0 - rho)) * vt * vt;
                w += weight;
                y += h;
            }
            x += h;
        }
        let (a, b) = g.rates_per_collision((t_tr, t_rot));
        assert!((w - 1.0).abs() < 1e-5, "{w}");
        assert!(
            (a - 0.5 * e_tr).abs() < 1e-4 * a.abs(),
            "{a} {}",
            0.5 * e_tr
        );
        assert!((b - e_rot).abs() < 1e-4 * b.abs().max(1e-3), "{b} {e_rot}");
    }

    #[test]
    fn smooth_disks_follow_haff() {
        // mu = 0: no tangential impulse; T_tr / T0 = 1 / (1 + t / t0)^2 in
        // time and exp(-(1 - eps^2) tau / 2) in collisions; RK4 with these
        // steps is exact to ~1e-10.
        let g = gas(0.8, 0.0, 0.5);
        let t0 = 1.0;
        let (a, b) = g.rates_per_collision((t0, 0.4));
        assert!((a + 0.5 * (1.0 - 0.64) * t0).abs() < 1e-15 && b == 0.0);
        let ts: Vec<f64> = (0..=10).map(|k| k as f64 * g.haff_t0(t0) * 0.5).collect();
        let sol = g.cool_in_time((t0, 0.4), &ts, 200);
        for (t, s) in ts.iter().zip(&sol) {
            assert!((s[0] - g.haff(t0, *t)).abs() < 1e-9, "{t} {s:?}");
            assert_eq!(s[1], 0.4);
        }
        let taus = [0.0, 1.0, 5.0, 20.0];
        for (tau, s) in taus.iter().zip(g.cool_in_collisions((t0, 0.0), &taus, 100)) {
            assert!((s[0] - (-(1.0 - 0.64) * tau / 2.0).exp()).abs() < 1e-9);
        }
        // tau(t) from the time integration agrees with the collisions'
        // own t(tau): integrate to t, read tau, integrate back.
        let s = g.cool_in_time((t0, 0.0), &[3e-3], 1000)[0];
        let back = g.cool_in_collisions((t0, 0.0), &[s[2]], 1000)[0];
        assert!((back[2] - 3e-3).abs() < 1e-9 * 3e-3, "{s:?} {back:?}");
    }

    #[test]
    fn energy_never_grows() {
        // E / N = T_tr + T_rot / 2 falls (or stays, elastic and smooth or
        // perfectly rough) for every material in docs/model.md's ranges.
        for eps in [0.5, 0.9, 1.0] {
            for mu in [0.0, 0.1, 0.5, 5.0] {
                for beta0 in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                    for r in [0.0, 0.5, 3.0] {
                        let (a, b) = gas(eps, mu, beta0).rates_per_collision((1.0, r));
                        assert!(a + 0.5 * b <= 1e-15, "{eps} {mu} {beta0} {r}: {a} {b}");
                    }
                }
            }
        }
    }

    #[test]
    fn enskog_pressure_is_henderson_when_elastic() {
        for nu in [0.05, 0.25, 0.5] {
            let h = (1.0 + nu * nu / 8.0) / ((1.0 - nu) * (1.0 - nu));
            assert!((pressure_factor(nu, 1.0) - h).abs() < 1e-14);
        }
        // Inelastic collisions carry (1 + eps) / 2 of the elastic transfer.
        let nu = 0.3;
        let ex = pressure_factor(nu, 0.8) - 1.0;
        assert!((ex - 0.9 * (pressure_factor(nu, 1.0) - 1.0)).abs() < 1e-14);
    }
}
