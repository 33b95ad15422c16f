//! `stack`: five disks released a nanometre apart on a floor. Hard disks
//! (the event-driven engine with the TC model) stay put; soft disks (the
//! DEM) sink to the closed-form static overlaps `n m g / k_w` on the floor
//! and `(n - 1 - k) m g / k_n` between disks `k` and `k + 1` (docs/model.md
//! section 6), which vanish as `t_c^2`. Bounds carry their reason;
//! measured values are quoted.

use compare::harness::{Comparison, Curve, MetricKind, Source};
use compare::scenario::stack::{compute, StackParams};
use std::sync::OnceLock;

fn run() -> &'static Comparison {
    static C: OnceLock<Comparison> = OnceLock::new();
    C.get_or_init(|| compute(&StackParams::default()).unwrap())
}

fn curve<'a>(obs: &str, src: Source) -> &'a Curve {
    run()
        .series("column")
        .and_then(|s| s.observable(obs))
        .and_then(|o| o.curve(src))
        .unwrap()
}

#[test]
fn dem_settles_to_the_static_overlaps() {
    for obs in ["bottom", "top"] {
        let m = run()
            .metric(
                "column",
                obs,
                Source::Dem,
                Source::Analytic,
                MetricKind::FinalRelErr,
            )
            .unwrap();
        // After 10 ms (1000 t_c) the damped oscillation of the column
        // (eps = 0.9 per contact duration) has died to a fraction of its
        // start (the 1 nm drop); measured 3.4e-4 (bottom), 2.1e-3 (top,
        // which carries the slowest mode). Bound 1%.
        assert!(m < 0.01, "{obs}: {m:e}");
    }
}

#[test]
fn hard_disks_stay_put_and_create_no_energy() {
    let p = StackParams::default();
    // Hard disks cannot sink below the touching column; they can only
    // bounce, and no higher than the gaps they were released with
    // (n gap0 d = 5 nm for the top disk). Measured: within 0.01 nm.
    let gaps_nm = p.n as f64 * p.gap0 * p.d * 1e6;
    for obs in ["bottom", "top"] {
        for &y in &curve(obs, Source::Ed).y {
            assert!(y > -1e-6 && y <= gaps_nm * (1.0 + 1e-9), "{obs}: {y} nm");
        }
    }
    // The kinetic energy never exceeds the potential energy of the gaps,
    // sum over disks of m g (k + 1) gap0 d.
    let a = 0.5e-3 * p.d;
    let m = scene::GLASS_DENSITY * std::f64::consts::PI * a * a;
    let drop: f64 = (1..=p.n).map(|k| k as f64 * p.gap0 * p.d * 1e-3).sum();
    let e_max = m * scene::G_STANDARD * drop;
    for &e in &curve("e_kin", Source::Ed).y {
        assert!(e <= e_max * (1.0 + 1e-9), "{e} > {e_max}");
    }
}

#[test]
fn the_static_overlap_vanishes_as_t_c_squared() {
    // Hard disks are the limit t_c -> 0 (docs/model.md section 6): the
    // static overlaps scale as m g / k ~ g t_c^2, so the ED/DEM offset of
    // the lowest disk falls by (1e-5 / 1e-6)^2 = 100 (measured 0.4949 to
    // 0.00513 nm, order 1.98). Bound: more than 50, an order above 1.7.
    let bottom = |t_c: f64| {
        let c = compute(&StackParams {
            dem_t_c_s: t_c,
            native: false,
            ..StackParams::default()
        })
        .unwrap();
        c.metric(
            "column",
            "bottom",
            Source::Dem,
            Source::Ed,
            MetricKind::FinalAbsErr,
        )
        .unwrap()
    };
    let (coarse, fine) = (bottom(1e-5), bottom(1e-6));
    assert!(coarse / fine > 50.0, "{coarse} -> {fine} nm");
}
