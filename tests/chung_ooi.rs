//! Chung & Ooi's particle-impact benchmarks (Granular Matter 13, 643
//! (2011); docs/model.md section 8) with glass disks (eps 0.97, mu 0.092,
//! beta0 0.44; Walton sticks up to 20.7 deg). The event-driven engine is
//! Walton's rule to round-off in all eight; the DEM's normal impacts last
//! `t_c` and peak at the damped oscillator's overlap; its restitutions
//! stay within their soft-contact deviations. Bounds carry their reason;
//! measured values are quoted.

use compare::harness::{Comparison, Curve, MetricKind, Source};
use compare::scenario::chung_ooi::{compute, ChungOoiParams};
use scene::Material;
use std::sync::OnceLock;

const SERIES: [&str; 8] = [
    "normal_pair",
    "normal_wall",
    "restitution",
    "oblique_speed",
    "oblique_tangential",
    "spin_wall",
    "spin_pair",
    "size_pair",
];

fn run() -> &'static Comparison {
    static C: OnceLock<Comparison> = OnceLock::new();
    C.get_or_init(|| compute(&ChungOoiParams::default()).unwrap())
}

fn curve<'a>(series: &str, obs: &str, src: Source) -> &'a Curve {
    run()
        .series(series)
        .and_then(|s| s.observable(obs))
        .and_then(|o| o.curve(src))
        .unwrap_or_else(|| panic!("{series}/{obs} {src} missing"))
}

#[test]
fn event_driven_engine_is_walton_in_every_benchmark() {
    let c = run();
    for series in SERIES {
        let s = c.series(series).unwrap();
        for o in &s.observables {
            if o.curve(Source::Ed).is_none() {
                continue;
            }
            let m = c
                .metric(
                    series,
                    &o.name,
                    Source::Ed,
                    Source::Analytic,
                    MetricKind::MaxRelErr,
                )
                .unwrap();
            // The same rule in another order of operations (measured at
            // most 3e-14).
            assert!(m.is_nan() || m < 1e-12, "{series}/{}: {m:e}", o.name);
        }
    }
}

#[test]
fn dem_normal_impacts_last_t_c_and_peak_at_the_oscillators_overlap() {
    let p = ChungOoiParams::default();
    for series in ["normal_pair", "normal_wall"] {
        let (dur, ovl) = (
            curve(series, "duration", Source::Dem),
            curve(series, "max_overlap", Source::Dem),
        );
        let exact = curve(series, "max_overlap", Source::Analytic);
        for ((&v, &d), &o) in dur.x.iter().zip(&dur.y).zip(&ovl.y) {
            // docs/dem.md: t_c within 2.3e-4 (measured 1.7e-4 here).
            assert!(
                (d * 1e-6 / p.dem_t_c_s - 1.0).abs() < 2.3e-4,
                "{series}: v {v}: {d} us"
            );
            // The largest overlap is sampled at the steps: a peak
            // delta_max cos(w dt / 2) at worst, (w dt)^2 / 8 = (pi / 50)^2 / 8
            // = 4.9e-4 below; measured 8e-5 relative. Bound 1e-3.
            let o_exact = exact.at(v).unwrap();
            assert!(
                (o / o_exact - 1.0).abs() < 1e-3,
                "{series}: v {v}: {o} vs {o_exact}"
            );
        }
    }
}

#[test]
fn dem_restitution_is_eps_over_its_range() {
    let c = run();
    for series in [
        "normal_pair",
        "normal_wall",
        "oblique_speed",
        "oblique_tangential",
        "spin_wall",
    ] {
        let m = c
            .metric(
                series,
                "eps",
                Source::Dem,
                Source::Ed,
                MetricKind::MaxAbsErr,
            )
            .unwrap();
        // No turning normal on a wall or in a head-on impact: the DEM's
        // normal error at eps >= 0.9, 2e-4 (docs/dem.md; measured 6.1e-5).
        assert!(m < 2e-4, "{series}: {m:e}");
    }
    let m = c
        .metric(
            "restitution",
            "eps",
            Source::Dem,
            Source::Ed,
            MetricKind::MaxAbsErr,
        )
        .unwrap();
    // eps from 0.1 to 1: the dashpot's jump at the contact's edges grows
    // with damping (docs/dem.md: 1.95e-3 at eps = 0.5 over onset phases;
    // measured 7.6e-4 at eps = 0.35 here). Bound 2e-3.
    assert!(m < 2e-3, "restitution: {m:e}");
}

#[test]
fn dem_tangential_restitution_sticks_and_slides_as_walton() {
    let p = ChungOoiParams::default();
    let tan_stick = Material::new(p.eps, p.mu, p.beta0).stick_tan_psi();
    for series in [
        "oblique_speed",
        "oblique_tangential",
        "spin_wall",
        "spin_pair",
    ] {
        let (dem, ed) = (
            curve(series, "beta", Source::Dem),
            curve(series, "beta", Source::Ed),
        );
        // tan psi = |v_t| / v_n of each point, from its x.
        let a = 0.5e-3 * p.d;
        for ((&x, &b_dem), &b_ed) in dem.x.iter().zip(&dem.y).zip(&ed.y) {
            let tan_psi = match series {
                "oblique_speed" => x.to_radians().tan(),
                "oblique_tangential" => x / p.v,
                "spin_wall" => a * x.abs() / p.v,
                _ => 2.0 * a * x.abs() / p.v,
            };
            if b_ed.is_nan() || (tan_psi / tan_stick - 1.0).abs() < 0.25 {
                // Head-on, or near the stick-slip transition: the latter
                // is an expected discrepancy (tests/expected_discrepancies.rs).
                continue;
            }
            let d = (b_dem - b_ed).abs();
            // Stick: the Coulomb cap at the contact's ends (measured up to
            // 4.7e-4 here, 7.3e-4 with the former half-period mapping;
            // 0.010 over onset phases in wall-friction);
            // slip: Coulomb's value within 1.1e-3 on a wall (docs/dem.md;
            // measured 5.5e-5). One bound, 0.015.
            assert!(d < 0.015, "{series}: x {x}: beta {b_dem} vs {b_ed}");
        }
    }
}

#[test]
fn unequal_disks_turn_the_normal_as_predicted() {
    let p = ChungOoiParams::default();
    let (dem, ed) = (
        curve("size_pair", "eps", Source::Dem),
        curve("size_pair", "eps", Source::Ed),
    );
    let tan = p.psi_pair.to_radians().tan();
    for ((&ratio, &e_dem), &e_ed) in dem.x.iter().zip(&dem.y).zip(&ed.y) {
        // As in tests/binary_collision.rs: the normal error 2e-4 plus
        // tan psi times the normal's turn v_t t_c / (a_1 + a_2)
        // (measured 4.4e-4 against 7.3e-4 at a_2 = a_1 / 4).
        let a_sum = 0.5e-3 * p.d * (1.0 + ratio);
        let bound = 2e-4 + p.v * tan * tan * p.dem_t_c_s / a_sum;
        assert!(
            (e_dem - e_ed).abs() < bound,
            "ratio {ratio}: {e_dem} vs {e_ed}"
        );
    }
}
