//! Where the models legitimately differ, and by how much at least.
//!
//! Each case is a discrepancy that the physics predicts (docs/model.md
//! sections 4, 6 and 7; docs/validation.md): it is asserted to stay ABOVE
//! a floor, with the reason. If one of these starts to agree, something
//! changed in an engine or in the harness (a model that should not be
//! able to reproduce the other now does, or a measurement lost its
//! meaning), and the test fails loudly so that somebody looks. The fall
//! and cooling scenarios keep their own entries in their test files.

use compare::harness::{Comparison, Curve, Source};
use compare::scenario::{binary_collision, chung_ooi, free_fall, stack, wall_friction};

fn curve<'a>(c: &'a Comparison, series: &str, obs: &str, src: Source) -> &'a Curve {
    c.series(series)
        .and_then(|s| s.observable(obs))
        .and_then(|o| o.curve(src))
        .unwrap_or_else(|| panic!("{series}/{obs} {src} missing"))
}

fn at(c: &Comparison, series: &str, obs: &str, src: Source, x: f64) -> f64 {
    let cv = curve(c, series, obs, src);
    let k =
        cv.x.iter()
            .position(|&xi| (xi - x).abs() < 1e-9 * x.abs().max(1.0))
            .unwrap_or_else(|| panic!("{series}/{obs} {src}: no point at {x}"));
    cv.y[k]
}

/// Near the stick-slip transition the DEM's Coulomb cap, active where the
/// normal force is small (start and end of the contact), makes its beta
/// differ from Walton's beta0 even though Walton's rule says "stick". The
/// deviation is scale-free: it does not shrink with t_c, and no tangential
/// mapping removes it (docs/dem.md, "Tangential mapping": a contact that
/// stuck throughout at the transition would need F_t proportional to F_n).
#[test]
fn dem_beta_departs_from_beta0_just_below_the_stick_slip_transition() {
    // Equal disks, paper materials: Walton sticks up to 63.2 deg; at
    // 60 deg the DEM gives beta0 - 0.0070 (0.0034 to 0.0073 over onset
    // phases gap_steps = 3.0 to 4.1; 0.0049 at t_c/dt = 1000), and still
    // 0.0070 at t_c = 1e-7 s. (The former half-period mapping: 0.0052,
    // 0.0041 to 0.0070.) Floor unchanged.
    for t_c in [1e-5, 1e-7] {
        let p = binary_collision::BinaryCollisionParams {
            dem_t_c_s: t_c,
            native: false,
            ..Default::default()
        };
        let c = binary_collision::compute(&p).unwrap();
        let d = (at(&c, "sweep", "beta", Source::Dem, 60.0)
            - at(&c, "sweep", "beta", Source::Ed, 60.0))
        .abs();
        // Floor 0.003: below the smallest deviation measured over phases.
        assert!(
            d > 0.003,
            "t_c {t_c}: DEM beta now within {d:e} of beta0 at 60 deg"
        );
    }
    // Walls (mu_low = 0.2, transition at 38.5 deg): at 35 deg the DEM's
    // beta is 0.0043 to 0.0078 below beta0_w over the same phases (0.0054
    // at the default phase).
    let c = wall_friction::compute(&wall_friction::WallFrictionParams {
        samples: 2,
        native: false,
        ..Default::default()
    })
    .unwrap();
    let d = (at(&c, "sweep_low_mu", "beta", Source::Dem, 35.0)
        - at(&c, "sweep_low_mu", "beta", Source::Ed, 35.0))
    .abs();
    assert!(
        d > 0.003,
        "wall: DEM beta now within {d:e} of beta0_w at 35 deg"
    );
    // Glass, two equal disks spinning at 36 rad/s: tan psi = 0.36, just
    // below the transition (0.378): the DEM's beta is 0.025 off.
    let c = chung_ooi::compute(&chung_ooi::ChungOoiParams {
        native: false,
        ..Default::default()
    })
    .unwrap();
    let cv = curve(&c, "spin_pair", "beta", Source::Dem);
    let k = cv.x.iter().position(|&w| w > 0.0).unwrap();
    let d = (cv.y[k] - curve(&c, "spin_pair", "beta", Source::Ed).y[k]).abs();
    assert!(
        d > 0.01,
        "glass pair: DEM beta now within {d:e} of Walton near the transition"
    );
}

/// The DEM's normal turns while two disks slide past each other, by about
/// `v_t t_c / (a_1 + a_2)`; measured in the frame of the first normal its
/// eps then drops at grazing incidence. A finite-t_c effect (it shrinks as
/// t_c: tests/binary_collision.rs), present at the default t_c.
#[test]
fn dem_eps_drops_at_grazing_incidence_between_disks() {
    let c = binary_collision::compute(&binary_collision::BinaryCollisionParams {
        native: false,
        ..Default::default()
    })
    .unwrap();
    let d = at(&c, "sweep", "eps", Source::Ed, 85.0) - at(&c, "sweep", "eps", Source::Dem, 85.0);
    // Predicted about tan psi v_t t_c / (a_1 + a_2) = 0.039, measured
    // 0.0355; floor 0.01.
    assert!(d > 0.01, "DEM eps at 85 deg now within {d:e} of ED");
}

/// rapier's impulse solver has no beta0: in a one-step contact its
/// friction either stops the contact point (beta = 0, dem's own impact
/// geometry, docs/dem.md) or, in the harness's geometry, where the disks
/// touch with the normal exactly along the line of centres, barely acts
/// (beta = -1, measured -0.9997 to -1.0000). Either is at least 0.4 from
/// Walton's beta0 = 0.5 in stick.
#[test]
fn rapier_native_beta_is_not_beta0_in_stick() {
    let c = binary_collision::compute(&binary_collision::BinaryCollisionParams::default()).unwrap();
    for psi in [10.0, 30.0, 50.0] {
        let b = at(&c, "sweep", "beta", Source::RapierNative, psi);
        assert!(
            (b - 0.5).abs() > 0.4,
            "psi {psi}: rapier-native beta {b} near beta0"
        );
    }
}

/// rapier's restitution is a velocity target of its solver, not a
/// collision law: at 1 m/s (3000 nm of overlap in the DEM, one 0.2 us
/// step in rapier) it returns eps = 0.39 on a wall and 0.78 between disks
/// for a target of 0.97.
#[test]
fn rapier_native_loses_restitution_at_high_speed() {
    let c = chung_ooi::compute(&chung_ooi::ChungOoiParams::default()).unwrap();
    for (series, floor) in [("normal_wall", 0.3), ("normal_pair", 0.1)] {
        let e = at(&c, series, "eps", Source::RapierNative, 1.0);
        // Floors: below the measured deficits 0.58 and 0.19.
        assert!(0.97 - e > floor, "{series}: rapier-native eps {e} at 1 m/s");
    }
}

/// rapier integrates by symplectic Euler over four substeps: its free
/// fall lags the parabola by g t dt / 8 (measured 0.12500 g t dt at 40 ms).
#[test]
fn rapier_native_free_fall_lags_at_first_order() {
    let c = free_fall::compute(&free_fall::FreeFallParams::default()).unwrap();
    let (t_ms, y) = curve(&c, "flight", "y", Source::RapierNative)
        .last()
        .unwrap();
    let exact = curve(&c, "flight", "y", Source::Analytic).at(t_ms).unwrap();
    let dt = 1e-5 / 50.0;
    let unit_mm = scene::G_STANDARD * t_ms * 1e-3 * dt * 1e3;
    // Floor 0.1 g t dt: a second-order integrator would lag by less than
    // 1e-5 of that.
    assert!(
        exact - y > 0.1 * unit_mm,
        "rapier-native lag {} mm",
        exact - y
    );
}

/// rapier keeps bodies apart by position correction: a resting column
/// has (next to) no overlap, unlike the soft-sphere static overlaps.
#[test]
fn rapier_native_stack_has_no_static_overlap() {
    let c = stack::compute(&stack::StackParams::default()).unwrap();
    let (t, top) = curve(&c, "column", "top", Source::RapierNative)
        .last()
        .unwrap();
    let soft = curve(&c, "column", "top", Source::Analytic).at(t).unwrap();
    // Measured -2.5e-4 nm against the soft -2.48 nm. Floor: half of it.
    assert!(
        (top - soft).abs() > 0.5 * soft.abs(),
        "rapier-native top {top} nm vs {soft}"
    );
}
