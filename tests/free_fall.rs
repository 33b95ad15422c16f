//! `free-fall`: a disk thrown under gravity for 40 ms. The event-driven
//! engine moves on the exact parabola and the DEM's velocity Verlet is
//! exact for a constant force, so both agree with
//! `r0 + v0 t + g t^2 / 2` to round-off (docs/model.md section 2). rapier's
//! own integrator lags by `g t dt / 8` (symplectic Euler over four
//! substeps): asserted as a measured fact in
//! `tests/expected_discrepancies.rs`.

use compare::harness::{MetricKind, Source};
use compare::scenario::free_fall::{compute, FreeFallParams};

#[test]
fn both_engines_follow_the_parabola_to_round_off() {
    let c = compute(&FreeFallParams::default()).unwrap();
    for obs in ["x", "y", "vy", "spin"] {
        let ed = c
            .metric(
                "flight",
                obs,
                Source::Ed,
                Source::Analytic,
                MetricKind::MaxRelErr,
            )
            .unwrap();
        // Each event-driven sample is one evaluation of the closed form
        // (measured 2.3e-16).
        assert!(ed < 1e-14, "ED {obs}: {ed:e}");
        let dem = c
            .metric(
                "flight",
                obs,
                Source::Dem,
                Source::Analytic,
                MetricKind::MaxRelErr,
            )
            .unwrap();
        // 2e5 Verlet steps, each exact up to a rounding of 1e-16 relative:
        // a random walk of the order sqrt(2e5) 1e-16 = 4.5e-14 to a drift
        // of 2e5 1e-16 = 2e-11 (measured 4.9e-12). Bound 1e-10.
        assert!(dem < 1e-10, "DEM {obs}: {dem:e}");
    }
}
