//! `wall-friction`: impacts on a wall with the seed paper's wall friction
//! (`mu_w = 10`, all sticking) and a low one (`mu_low = 0.2`, stick-slip
//! transition at 38.5 deg), and a disk rolling or sliding down a wall
//! inclined 60 deg. The event-driven engine is Walton's rule to round-off,
//! the DEM's impacts stay within their soft-contact deviations, and the
//! DEM follows the incline's closed form (rolling `a = (2/3) g sin theta`,
//! sliding `a = g (sin theta - mu cos theta)`). Bounds carry their reason;
//! measured values are quoted. The event-driven disk on the incline is a
//! sustained contact: bounces of period `2 t_c` (the TC model's lift,
//! docs/ed.md "Sustained contact with immobile partners"), which follow
//! the closed form too.

use compare::harness::{Comparison, Curve, MetricKind, Source};
use compare::scenario::wall_friction::{compute, WallFrictionParams};
use scene::Material;
use std::sync::OnceLock;

fn run() -> &'static Comparison {
    static C: OnceLock<Comparison> = OnceLock::new();
    C.get_or_init(|| compute(&WallFrictionParams::default()).unwrap())
}

fn curve<'a>(c: &'a Comparison, series: &str, obs: &str, src: Source) -> &'a Curve {
    c.series(series)
        .and_then(|s| s.observable(obs))
        .and_then(|o| o.curve(src))
        .unwrap_or_else(|| panic!("{series}/{obs} {src} missing"))
}

#[test]
fn event_driven_wall_impacts_are_walton_to_round_off() {
    let c = run();
    for series in ["sweep", "sweep_low_mu"] {
        for obs in ["eps", "beta", "spin1", "vt1", "rebound_angle"] {
            let m = c
                .metric(
                    series,
                    obs,
                    Source::Ed,
                    Source::Analytic,
                    MetricKind::MaxRelErr,
                )
                .unwrap();
            // Same formula, another order of operations (measured 7e-15).
            assert!(m < 1e-12, "{series}/{obs}: {m:e}");
        }
    }
}

#[test]
fn dem_wall_impacts_stick_and_slide_as_walton() {
    let c = run();
    let p = WallFrictionParams::default();
    for (series, mu) in [("sweep", p.mu_w), ("sweep_low_mu", p.mu_low)] {
        let m = c
            .metric(
                series,
                "eps",
                Source::Dem,
                Source::Ed,
                MetricKind::MaxAbsErr,
            )
            .unwrap();
        // A wall's normal does not turn: only the DEM's normal error,
        // 2e-4 at t_c/dt = 50 (docs/dem.md; measured 2.6e-5).
        assert!(m < 2e-4, "{series}: eps {m:e}");
        let stick = (Material::new(p.eps_w, mu, p.beta0_w).stick_tan_psi())
            .atan()
            .to_degrees();
        let (dem, ed) = (
            curve(c, series, "beta", Source::Dem),
            curve(c, series, "beta", Source::Ed),
        );
        for ((&psi, &b_dem), &b_ed) in dem.x.iter().zip(&dem.y).zip(&ed.y) {
            let d = (b_dem - b_ed).abs();
            if psi > 0.0 && psi < stick - 5.0 {
                // Stick: the Coulomb cap where F_n is small (measured up
                // to 0.010 over onset phases gap_steps = 3.0 to 4.1,
                // 0.0041 at the default; 0.011 and 0.0054 with the former
                // half-period mapping).
                assert!(d < 0.015, "{series}: psi {psi}: beta {b_dem} vs {b_ed}");
            } else if psi > stick + 5.0 {
                // Slip on a wall: within 1.1e-3 for tan psi >= 2.5
                // (docs/dem.md); measured 1.6e-4 at the default phase,
                // 1.14e-3 at 45 deg with gap_steps = 3.0.
                assert!(d < 2e-3, "{series}: psi {psi}: beta {b_dem} vs {b_ed}");
            }
        }
    }
}

#[test]
fn dem_rolls_and_slides_down_the_incline_as_the_closed_form() {
    let c = run();
    for series in ["incline_roll", "incline_slide"] {
        for obs in ["v", "spin", "slip"] {
            let m = c
                .metric(
                    series,
                    obs,
                    Source::Dem,
                    Source::Analytic,
                    MetricKind::FinalRelErr,
                )
                .unwrap();
            // Relative to the final closed-form value (the observables'
            // scale). Rolling: the tangential spring holds the contact
            // point, measured 6e-13. Sliding: the Coulomb force follows
            // the normal force, which still oscillates after the
            // nanometre drop of the release (eps_w = 0.99 damps it
            // slowly); its mean is m g cos theta: measured 2.3e-6 to
            // 7.0e-6. Bound 1e-4.
            assert!(m < 1e-4, "{series}/{obs}: {m:e}");
        }
        let m = c
            .metric(
                series,
                "s",
                Source::Dem,
                Source::Analytic,
                MetricKind::FinalRelErr,
            )
            .unwrap();
        // The distance keeps the start-up transient: during the first
        // contact durations the disk slips before the tangential spring
        // holds (an excess speed of order g sin theta t_c / 3 = 3e-5 m/s
        // for 1e-5 s), measured 3.2e-5 of the 1.13 mm rolled.
        assert!(m < 1e-4, "{series}/s: {m:e}");
    }
}

#[test]
fn event_driven_rolls_and_slides_down_the_incline_as_the_closed_form() {
    let c = run();
    for (series, obs) in [
        ("incline_roll", "v"),
        ("incline_roll", "spin"),
        ("incline_slide", "v"),
    ] {
        let m = c
            .metric(
                series,
                obs,
                Source::Ed,
                Source::Analytic,
                MetricKind::FinalRelErr,
            )
            .unwrap();
        // The disk bounces every 2 t_c with the weight carried on average;
        // Walton's rule at each bounce (eps_w = 0.99) gives the Coulomb
        // force (1 + eps_w) / 2 of its full value, so sliding is faster by
        // mu g cos theta (1 - eps_w) / 2 t = 1e-4 m/s, 6.5e-4 of v after
        // 20 ms (measured 5.3e-4); rolling needs less than the Coulomb
        // bound (measured 2.6e-5 in v, 4e-5 in spin). Bound 1e-3: above
        // the sliding estimate.
        assert!(m < 1e-3, "{series}/{obs}: {m:e}");
    }
}

#[test]
fn rapier_native_rolls_down_the_incline() {
    // rapier's friction holds a sustained contact: rolling within 1e-4 of
    // the closed form at the end (measured 1.1e-5 in v).
    let c = run();
    let (t, v) = curve(c, "incline_roll", "v", Source::RapierNative)
        .last()
        .unwrap();
    let exact = curve(c, "incline_roll", "v", Source::Analytic)
        .at(t)
        .unwrap();
    assert!(((v - exact) / exact).abs() < 1e-4, "{v} vs {exact}");
}

#[test]
#[ignore = "a 200 ms incline: 1e6 DEM steps per series, about a second in release"]
fn dem_keeps_rolling_and_sliding_for_200_ms() {
    // Ten times the default duration: the DEM's contact must not drift
    // from the closed form as the disk speeds up (same bound and reason
    // as dem_rolls_and_slides_down_the_incline_as_the_closed_form).
    let c = compute(&WallFrictionParams {
        t_end_ms: 200.0,
        samples: 20,
        n_psi: 2,
        native: false,
        ..WallFrictionParams::default()
    })
    .unwrap();
    for series in ["incline_roll", "incline_slide"] {
        for obs in ["v", "spin", "slip"] {
            let m = c
                .metric(
                    series,
                    obs,
                    Source::Dem,
                    Source::Analytic,
                    MetricKind::FinalRelErr,
                )
                .unwrap();
            assert!(m < 1e-4, "{series}/{obs}: {m:e}");
        }
    }
}
