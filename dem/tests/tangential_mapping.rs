//! The tangential mapping (docs/dem.md, "Tangential mapping"): which time
//! the Cundall-Strack spring and dashpot are tuned to. The default,
//! [`TangentialMapping::Release`], makes the free tangential oscillation
//! rebound with `beta0` at the release time `t_*` at which the normal force
//! returns to zero (from then on the Coulomb cap `mu max(F_n, 0)` is zero);
//! [`TangentialMapping::HalfPeriod`] tunes it to `t_c` and is cut at `t_*`
//! before it completes.
//!
//! An isolated binary impact of the linear law is self-similar in `t_c`
//! (every force, time and the step scale with it), and the realised `beta`
//! depends on `tan psi` and `mu` only through `tan psi / mu` (the cap
//! `mu F_n` against a tangential force proportional to `v_t`). Its
//! deviation from `beta0` in stick is therefore a function of `eps`,
//! `beta0` and `tan psi / mu` alone, plus the time-step error at the fixed
//! `t_c / dt`.

use dem::impact::{measure, walton_beta, ImpactSetup, Target};
use dem::law::release_time;
use dem::{DemParams, TangentialMapping};
use scene::{Material, Q_DISK};
use std::f64::consts::PI;

fn beta(m: Material, tan_psi: f64, mapping: TangentialMapping, dt_fraction: f64) -> f64 {
    let s = ImpactSetup::new(Target::Wall, m).with_tangential(0.1 * tan_psi);
    let p = DemParams {
        dt_fraction,
        tangential_mapping: mapping,
        ..DemParams::default()
    };
    measure(&s, p).expect("impact runs").beta
}

/// The predicted deep-stick deviation of the release mapping per unit
/// `tan psi / mu` (docs/dem.md, "Tangential mapping"): near `t_*` the
/// normal force falls as `F_n = A (t_* - t)`, `A = k_n |d delta/dt (t_*)|`,
/// while the free tangential force stays at `B = m_t dv_t/dt (t_*)`; the cap
/// takes over for the last `B / (mu A)` of the contact and removes the
/// impulse `B^2 / (2 mu A)`, so `beta - beta0 = S tan psi / mu` with
/// `S = (m_t / m_ij) (B / v_t)^2 / (2 (A / v_n))` in units of `m_t` and
/// `m_ij`. Valid while the contact does not also slide at its start
/// (`tan psi < mu gamma_n / gamma_t`, where the dashpots' jump at the onset
/// stays under the cap).
fn end_slide_slope(eps: f64, beta0: f64) -> f64 {
    let t_c = 1.0;
    let ts = release_time(eps, t_c);
    let (w, eta) = (PI / t_c, -eps.ln() / t_c);
    // d delta/dt at t_* per unit approach speed, and A / (m_ij v_n).
    let rate = (-eta * ts).exp() * ((w * ts).cos() - eta / w * (w * ts).sin());
    let a = (w * w + eta * eta) * rate.abs();
    let mt = Q_DISK / (1.0 + Q_DISK);
    // B / (m_t v_t): half a damped period in t_*, dv/dt = 2 eta_t beta0 v_t
    // at its end; the undamped spring, dv/dt = -w_t sin(w_t t_*) v_t.
    let b = if beta0 > 0.0 {
        2.0 * (-beta0.ln() / ts) * beta0
    } else {
        let wt = (-beta0).acos() / ts;
        -wt * (1.0 - beta0 * beta0).sqrt()
    };
    mt * b * b.abs() / (2.0 * a)
}

/// The mapping's own claim: a sticking impact with `tan psi / mu -> 0`
/// rebounds with beta0 at every eps (and the half-period mapping does not).
/// At `tan psi = 0.02`, `mu = 0.5`, `t_c / dt = 800` on a wall, measured
/// `beta - beta0` with the release mapping: +1.6e-4 to +9.0e-4
/// (`beta0 = 0.5`), +1.9e-5 to +3.0e-4 (0.1), -5.6e-4 to -1.25e-3 (-0.5)
/// over eps = 0.5, 0.7, 0.9, 0.98, 1. Bound 2e-3: the end slide
/// `S tan psi / mu` of [`end_slide_slope`], at most 1.3e-3 here (beta0 =
/// -0.5, eps = 0.5), plus the step's resolution of that slide, which lasts
/// about one step here (measured up to 5e-4 between t_c / dt = 200 and
/// 800). The half-period mapping, cut at t_* before its rebound completes,
/// is off by 0.010 to 0.121 at eps <= 0.9 (+0.050 at eps = 0.5, beta0 =
/// 0.5, what the release time predicts): floor 0.005.
#[test]
fn release_mapping_sticks_with_beta0_at_every_eps() {
    for beta0 in [0.5, 0.1, -0.5] {
        for eps in [0.5, 0.7, 0.9, 0.98, 1.0] {
            let m = Material::new(eps, 0.5, beta0);
            let release = beta(m, 0.02, TangentialMapping::Release, 800.0);
            assert!(
                (release - beta0).abs() < 2e-3,
                "eps {eps} beta0 {beta0}: release mapping beta {release}"
            );
            if eps <= 0.9 {
                let half = beta(m, 0.02, TangentialMapping::HalfPeriod, 800.0);
                assert!(
                    (half - beta0).abs() > 5e-3,
                    "eps {eps} beta0 {beta0}: half-period beta {half} now near beta0"
                );
            }
        }
    }
}

/// The deep-stick floor is the end slide, linear in `tan psi / mu` with the
/// slope of [`end_slide_slope`], and the same at every `mu` for the same
/// `tan psi / mu`. Cases resolved by the step (the slide lasts 5 to 70
/// steps at `t_c / dt = 2000`) and without a slide at the start. Measured
/// ratio of the deviation to the prediction: 0.989 and 0.969 (eps 0.9,
/// beta0 0.5, x = 0.1, 0.2), 0.935 and 0.875 (eps 0.5, x = 0.2, 0.4), 1.013
/// (eps 0.5, beta0 0.1), 0.994, 0.989, 0.966 (beta0 = -0.5). It falls as
/// `1 - c x` with `c` up to 0.3: the prediction is the leading order in the
/// slide's window, over which the free force itself changes. Bound 15 %,
/// above that second-order term at `x <= 0.4`. The deviations at
/// `mu = 0.5` and 2 agree to 1e-9 (measured: to all printed digits).
#[test]
fn deep_stick_deviation_is_the_predicted_end_slide() {
    // (eps, beta0, tan psi / mu).
    for (eps, beta0, x) in [
        (0.9f64, 0.5f64, 0.1),
        (0.9, 0.5, 0.2),
        (0.5, 0.5, 0.2),
        (0.5, 0.5, 0.4),
        (0.5, 0.1, 0.4),
        (0.9, -0.5, 0.2),
        (0.9, -0.5, 0.5),
        (0.5, -0.5, 0.5),
    ] {
        // No slide at the start: the dashpots' onset forces gamma_t v_t
        // and mu gamma_n v_n, so tan psi / mu below gamma_n / gamma_t.
        if beta0 > 0.0 {
            let mt = Q_DISK / (1.0 + Q_DISK);
            let onset = eps.ln() * release_time(eps, 1.0) / (mt * beta0.ln());
            assert!(x < onset, "eps {eps} beta0 {beta0}: x {x} >= {onset}");
        }
        let predicted = end_slide_slope(eps, beta0) * x;
        let at = |mu: f64| {
            let m = Material::new(eps, mu, beta0);
            beta(m, x * mu, TangentialMapping::Release, 2000.0) - beta0
        };
        let d0 = at(0.5);
        for mu in [0.5, 2.0] {
            let d = at(mu);
            assert!(
                (d - d0).abs() < 1e-9,
                "eps {eps} beta0 {beta0} x {x}: mu {mu} gives {d:e}, mu 0.5 {d0:e}"
            );
            assert!(
                (d / predicted - 1.0).abs() < 0.15,
                "eps {eps} beta0 {beta0} tan psi / mu {x} mu {mu}: deviation {d:e}, predicted {predicted:e}, ratio {}",
                d / predicted
            );
        }
    }
}

/// Just below the stick-slip transition no mapping can stick: Walton's
/// impulses there are in the ratio `mu`, so a contact that never slides
/// would need `F_t(t) = mu F_n(t)` at every instant, a tangential force
/// history proportional to the normal one, which the linear tangential
/// oscillator has only if its frequency and damping are the normal ones
/// (`beta0 = eps`). The cap acts, the contact slides, and beta falls below
/// beta0 by an amount set by `tan psi / mu` alone, the same for both
/// mappings and every `mu`. Measured on a wall (eps 0.98, beta0 0.5,
/// `t_c / dt = 1000`) at 0.9, 0.95 and 1 times the transition's `tan psi`:
/// -0.0077, -0.0178, -0.0371 (release), -0.0078, -0.0181, -0.0374
/// (half-period). Asserted: above the floor 0.005 at 0.9 and 0.03 at the
/// transition, for mu = 0.2 and 2, both mappings within 1e-3 of each other.
#[test]
fn the_transition_keeps_a_floor_of_the_coulomb_cap() {
    for mu in [0.2, 2.0] {
        let m = Material::new(0.98, mu, 0.5);
        let stick = mu * (1.0 + m.eps) * (1.0 + 1.0 / Q_DISK) / (1.0 + m.beta0);
        for (x, floor) in [(0.9, 0.005), (1.0, 0.03)] {
            let t = x * stick;
            let w = walton_beta(&m, t);
            let r = beta(m, t, TangentialMapping::Release, 1000.0) - w;
            let h = beta(m, t, TangentialMapping::HalfPeriod, 1000.0) - w;
            assert!(r < -floor && h < -floor, "mu {mu} x {x}: {r:e}, {h:e}");
            assert!((r - h).abs() < 1e-3, "mu {mu} x {x}: {r:e} vs {h:e}");
        }
    }
}
