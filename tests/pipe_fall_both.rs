//! The paper's pipe at small size in both engines (issue "The paper's
//! whole experiment in the soft-contact reference", point 3): 200 disks in
//! a 5.2 mm pipe (about 40 rows), the dynamic preparation in each engine,
//! the Fig. 1 materials, 10 ms of fall; the DEM (spring-dashpot, `dem_t_c =
//! 1e-5 s`) against the event-driven engine, observable by observable.
//!
//! Why the bounds are what they are: a small pile's fall is chaotic, so two
//! ED runs of neighbouring seeds already differ at 10 ms. Measured over
//! seeds 1 to 6 (`compare run pipe-fall --set n=200 --set width=5.2 --set
//! t_end=10 --set seed=S`), the relative standard deviations of the ED's
//! values at 10 ms are: centre-of-mass lag 0.10, wall-layer `v_y` 0.06,
//! centre-layer `v_y` 0.10, dissipated energy 0.05, mean activity 0.50, and
//! the core packing fraction 0.0025 absolute. The DEM run of the same seed
//! is one more realization whose contacts are soft and last 1e-5 s; it must
//! lie within three of those spreads. A model error of the DEM's mapping
//! or of the protocol (a preparation that does not carry the weight, a
//! missing wall friction, a wrong clock after t = 0) moves these values by
//! far more: the lag by a factor of several, the wall layer's lag to zero.

use compare::harness::{MetricKind, Source};
use compare::scenario::pipe_fall::both::run_both;
use compare::scenario::pipe_fall::params::EngineKind;
use compare::scenario::pipe_fall::PipeFallParams;

#[test]
fn the_small_pipe_falls_alike_in_both_engines() {
    let dir = tempfile::tempdir().unwrap();
    let p = PipeFallParams {
        n: 200,
        width_mm: 5.2,
        t_end_ms: 10.0,
        seed: 1,
        engine: EngineKind::Both,
        ..PipeFallParams::default()
    };
    let c = run_both(&p, dir.path(), &()).unwrap();
    let final_rel = |obs: &str| {
        c.metric(
            "fall",
            obs,
            Source::Dem,
            Source::Ed,
            MetricKind::FinalRelErr,
        )
        .unwrap_or_else(|| panic!("no final_rel_err for {obs}"))
    };
    let final_abs = |obs: &str| {
        c.metric(
            "fall",
            obs,
            Source::Dem,
            Source::Ed,
            MetricKind::FinalAbsErr,
        )
        .unwrap_or_else(|| panic!("no final_abs_err for {obs}"))
    };
    // Three seed spreads each (module docs).
    for (obs, bound) in [
        ("com_lag", 0.30),
        ("vy_wall", 0.18),
        ("vy_centre", 0.30),
        ("e_diss", 0.15),
        ("activity", 1.5),
    ] {
        let e = final_rel(obs);
        assert!(
            e < bound,
            "{obs}: DEM vs ED final relative error {e}, bound {bound}"
        );
    }
    let e = final_abs("phi_core");
    assert!(e < 0.0075, "phi_core: DEM vs ED final difference {e}");
    // Neither pile cracks or dilutes in 10 ms: the counts agree exactly.
    for obs in ["cracks", "bands"] {
        assert_eq!(final_abs(obs), 0.0, "{obs}");
    }
    // Both engines' outputs and the comparison's are there, and the DEM's
    // preparation carried its weight too (5 %, the ED's bound of
    // compare/tests/prep.rs for this pile).
    for f in [
        "ed/summary.csv",
        "dem/summary.csv",
        "metrics.csv",
        "fall.csv",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let field = |k: &str| {
        c.fields
            .iter()
            .find(|f| f.0 == k)
            .map(|f| f.1.parse::<f64>().unwrap())
            .unwrap_or_else(|| panic!("no field {k}"))
    };
    assert!(field("hydrostatic_max_rel_err") < 0.05);
    assert!(field("dem_hydrostatic_max_rel_err") < 0.05);
}
