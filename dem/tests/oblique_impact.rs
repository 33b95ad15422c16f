//! Oblique impacts (Chung & Ooi 2011, tests 4-5): the realised tangential
//! restitution `beta` against Walton's three-parameter model (docs/model.md
//! section 3), `beta = min(beta0, -1 + mu (1 + eps)(1 + 1/q) / tan psi)`.
//!
//! The spring-dashpot contact is not Walton's instantaneous collision: the
//! Coulomb cap `mu F_n` acts where the normal force is small, at the start
//! and the end of the contact (and, from the release time `t_*` on, where
//! the unclipped normal force turns attractive, cuts the tangential force
//! entirely; the default tangential mapping tunes the spring to rebound
//! with `beta0` at `t_*`, docs/dem.md "Tangential mapping"). The measured
//! deviations below are those of the model, not tuning targets.
//! Material: eps = 0.9, mu = 0.5, beta0 = 0.5; sticking for
//! tan psi <= mu (1 + eps) 3 / (1 + beta0) = 1.9.

use dem::impact::{measure, walton_beta, ImpactSetup, Target};
use dem::{DemParams, TangentialRescale};
use scene::Material;

const M: Material = Material::new(0.9, 0.5, 0.5);

fn beta(target: Target, m: Material, tan_psi: f64, v_n: f64, params: DemParams) -> f64 {
    let s = ImpactSetup {
        v_n,
        ..ImpactSetup::new(target, m)
    }
    .with_tangential(v_n * tan_psi);
    measure(&s, params).expect("impact runs").beta
}

/// Sticking impacts rebound tangentially with beta near beta0. Measured on
/// the wall at t_c/dt = 50: 0.498 (tan psi 0.1), 0.506 (0.3), 0.504 (0.5),
/// 0.500 (1.0), 0.500 (1.5); near the transition 0.486 (1.8, Walton 0.5),
/// where the cap must act (docs/dem.md, "Tangential mapping"). With the
/// former half-period mapping 0.511, 0.518, 0.511, 0.503, 0.500, 0.486:
/// its oscillation was cut at `t_*` before it completed. Bound 0.03
/// around beta0, kept: the largest deviation is now -0.014, at 1.8.
#[test]
fn sticking_rebounds_with_beta0() {
    for target in [Target::Wall, Target::Disk] {
        for tan_psi in [0.1, 0.3, 0.5, 1.0, 1.5, 1.8] {
            let b = beta(target, M, tan_psi, 0.1, DemParams::default());
            assert!(
                (b - M.beta0).abs() < 0.03,
                "{target:?} tan psi {tan_psi}: beta {b}"
            );
        }
    }
}

/// With the seed paper's wall material (eps_w = 0.99, mu_w = 10) the
/// contact sticks at every angle tried. Measured beta at t_c/dt = 50:
/// 0.4972 (tan psi 0.1), 0.4992 (1), 0.5045 (3), 0.5007 (10); at 400:
/// 0.4994, 0.5006, 0.5002, 0.5000 (half-period mapping: 0.4987, 0.5007,
/// 0.5058, 0.5010 and 0.5008, 0.5017, 0.5005, 0.5001). Bound 0.01 around
/// beta0.
#[test]
fn high_friction_wall_sticks_at_all_angles() {
    let m = Material::new(0.99, 10.0, 0.5);
    for tan_psi in [0.1, 1.0, 3.0, 10.0] {
        let b = beta(Target::Wall, m, tan_psi, 0.1, DemParams::default());
        assert!((b - 0.5).abs() < 0.01, "tan psi {tan_psi}: beta {b}");
    }
}

/// Sliding impacts follow Walton's -1 + mu (1 + eps) 3 / tan psi. Measured
/// on the wall: 0.1411 vs 0.1400 (tan psi 2.5), -0.0491 vs -0.0500 (3),
/// -0.2868 vs -0.2875 (4), -0.5246 vs -0.5250 (6), -0.7147 vs -0.7150 (10),
/// -0.8574 vs -0.8575 (20). Bound 0.005: the cap at the contact's edges
/// again, of order the sticking deviation times the share of the contact
/// that sticks.
#[test]
fn sliding_follows_walton_on_a_wall() {
    for tan_psi in [2.5, 3.0, 4.0, 6.0, 10.0, 20.0] {
        let b = beta(Target::Wall, M, tan_psi, 0.1, DemParams::default());
        let w = walton_beta(&M, tan_psi);
        assert!(
            (b - w).abs() < 0.005,
            "tan psi {tan_psi}: beta {b}, Walton {w}"
        );
    }
}

/// Between two disks the normal turns while they slide past each other, by
/// about v_t t_c / (a_i + a_j) (1e-2 rad at v_t = 1 m/s, t_c = 1e-5 s,
/// 1 mm disks): at v_n = 0.1 m/s and tan psi = 10 that alone moves beta by
/// 0.016 and eps from 0.90 to 0.80 in the frame of the first normal. At
/// v_n = 0.01 m/s the turn is ten times smaller; measured deviations from
/// Walton there: +6.3e-4 (tan psi 2.5), -1.4e-5 (4), -1.4e-3 (10).
/// Bound 5e-3.
#[test]
fn sliding_follows_walton_between_disks() {
    for tan_psi in [2.5, 4.0, 10.0] {
        let b = beta(Target::Disk, M, tan_psi, 0.01, DemParams::default());
        let w = walton_beta(&M, tan_psi);
        assert!(
            (b - w).abs() < 5e-3,
            "tan psi {tan_psi}: beta {b}, Walton {w}"
        );
    }
}

/// The rescale that puts the spring alone at the Coulomb limit (the
/// shorthand of docs/model.md section 6) lets the dashpot charge the spring
/// when it alone pushes the trial force over the cap, early in the impact:
/// measured beta = 1.10 at tan psi = 0.3 and t_c/dt = 200 (0.51 at 50: it
/// does not converge), above 1, where the default (spring plus dashpot at
/// the limit) gives 0.504 (1.19, 0.52 and 0.514 with the half-period
/// mapping). This test
/// keeps the reason for the default.
#[test]
fn spring_only_rescale_overshoots() {
    let fine = |rescale| DemParams {
        dt_fraction: 200.0,
        tangential_rescale: rescale,
        ..Default::default()
    };
    let spring = beta(Target::Wall, M, 0.3, 0.1, fine(TangentialRescale::Spring));
    let default = beta(
        Target::Wall,
        M,
        0.3,
        0.1,
        fine(TangentialRescale::SpringDashpot),
    );
    assert!(spring > 1.0, "spring-only rescale gave beta {spring}");
    assert!(
        (default - 0.5).abs() < 0.03,
        "default rescale gave beta {default}"
    );
}
