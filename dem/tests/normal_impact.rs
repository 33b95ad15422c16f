//! Normal impacts on a wall and between two disks (Chung & Ooi, Granular
//! Matter 13, 643 (2011), tests 1-3 and 8): realised restitution and
//! contact duration of the spring-dashpot model against the targets `eps`
//! and `t_c` it was built from (docs/model.md section 6).
//!
//! Each figure is the worst over eight onset phases (where inside a time
//! step the contact begins), since the discretisation error depends on it.

use dem::impact::{measure, ImpactSetup, Target};
use dem::DemParams;
use scene::Material;

const PHASES: usize = 8;

/// Worst relative errors of eps and of the contact duration over the phases.
fn worst(setup: ImpactSetup, params: DemParams) -> (f64, f64) {
    let eps = setup.material.eps;
    let (mut e_worst, mut t_worst) = (0.0f64, 0.0f64);
    for k in 0..PHASES {
        let s = ImpactSetup {
            gap_steps: 3.0 + k as f64 / PHASES as f64,
            ..setup
        };
        let o = measure(&s, params).expect("impact runs");
        let e = o.eps / eps - 1.0;
        let t = o.contact.duration() / params.t_c - 1.0;
        if e.abs() > e_worst.abs() {
            e_worst = e;
        }
        if t.abs() > t_worst.abs() {
            t_worst = t;
        }
    }
    (e_worst, t_worst)
}

fn setups(eps: f64) -> Vec<ImpactSetup> {
    let m = Material::new(eps, 0.5, 0.5);
    let unequal = ImpactSetup {
        radius2: 1.0e-3,
        ..ImpactSetup::new(Target::Disk, m)
    };
    vec![
        ImpactSetup::new(Target::Wall, m),
        ImpactSetup::new(Target::Disk, m),
        unequal,
    ]
}

fn at(frac: f64) -> DemParams {
    DemParams {
        dt_fraction: frac,
        ..Default::default()
    }
}

/// The bound: realised eps within 0.2% of the target at
/// t_c / dt = 50, over the paper's range 0.9 <= eps <= 1. Measured worst:
/// 2.0e-4 (eps = 0.9), 4.9e-5 (eps = 0.98), 1.6e-5 (eps = 1), the same for
/// the wall, equal disks and a disk against one twice its size (k_n scales
/// with the reduced mass, so t_c and eps do not depend on the masses); at
/// t_c/dt = 50.5 the onset and end errors do not cancel: 6.6e-4 at eps 0.9.
#[test]
fn restitution_within_0_2_percent_at_dt_fraction_50() {
    for eps in [0.9, 0.95, 0.98, 0.99, 1.0] {
        for s in setups(eps) {
            // 50.5: t_c not a whole number of steps, so that the onset and
            // end errors do not cancel.
            for frac in [50.0, 50.5] {
                let (e, _) = worst(s, at(frac));
                assert!(
                    e.abs() < 2e-3,
                    "{:?} eps {eps} frac {frac}: relative error {e:.3e}",
                    s.target
                );
            }
        }
    }
}

/// Halving dt divides the eps error by about 4 (second order). Measured
/// ratios 3.9 to 4.9 at eps = 0.5 and 0.9; the bound 3 leaves room for the
/// phase sampling. At eps = 0.5 the error at t_c/dt = 50 is 1.95e-3, just
/// inside 0.2%: strong damping is where the step matters most.
#[test]
fn restitution_converges_at_second_order() {
    for eps in [0.5, 0.9] {
        let s = ImpactSetup::new(Target::Disk, Material::new(eps, 0.5, 0.5));
        let errs: Vec<f64> = [50.0, 100.0, 200.0]
            .iter()
            .map(|&f| worst(s, at(f)).0.abs())
            .collect();
        for w in errs.windows(2) {
            assert!(w[0] / w[1] > 3.0, "eps {eps}: errors {errs:?}");
        }
    }
}

/// The bound: contact duration t_c within 1%. Measured worst
/// 2.3e-4 at t_c/dt = 50 (the onset and end are interpolated inside the
/// step), so the check also holds at 0.1%.
#[test]
fn contact_duration_is_t_c() {
    for eps in [0.5, 0.9, 0.98, 1.0] {
        for s in setups(eps) {
            let (_, t) = worst(s, at(50.0));
            assert!(
                t.abs() < 1e-3,
                "{:?} eps {eps}: duration error {t:.3e}",
                s.target
            );
        }
    }
}

/// Without the edge correction the jump of the dashpot force at the onset
/// and end of a contact costs an impulse of order gamma_n v dt: the error is
/// first order. (When t_c / dt is an integer the onset and end errors cancel
/// except for onsets on a step boundary, hence the half-integer ratio.)
/// Measured at eps = 0.9: worst 2.6e-3 at 50.5, 2.0e-3 at 101, 1.0e-3 at 202
/// (ratio 2.0); with the correction 6.6e-4, 4.8e-5, 1.2e-5. This is why the
/// correction is on by default.
#[test]
fn without_edge_correction_the_error_is_first_order() {
    let s = ImpactSetup::new(Target::Wall, Material::new(0.9, 0.5, 0.5));
    let p = |f| DemParams {
        edge_correction: false,
        ..at(f)
    };
    let e50 = worst(s, p(50.5)).0.abs();
    let e101 = worst(s, p(101.0)).0.abs();
    let e202 = worst(s, p(202.0)).0.abs();
    assert!(e50 > 2e-3, "error {e50:.3e} should exceed the 0.2% bound");
    // First order: ratio 2 (between 1.5 and 2.8, clearly not 4).
    assert!((1.5..2.8).contains(&(e101 / e202)), "ratio {}", e101 / e202);
}

/// With `clip_attractive` the contact releases when k_n delta + gamma_n
/// d(delta)/dt reaches zero, before the overlap closes, at a rebound speed
/// larger than eps v. For the oscillator delta = (v/w) e^(-eta t) sin(w t)
/// the release is at tan(w t*) = -2 eta w / (w^2 - eta^2), and the realised
/// restitution e^(-eta t*) |cos(w t*) - (eta/w) sin(w t*)|: +0.23% above
/// eps = 0.9, +10% above eps = 0.5. The simulation matches it to 1e-4
/// relative at t_c/dt = 200 (its discretisation error there).
#[test]
fn clipping_the_attractive_force_matches_its_analytic_restitution() {
    for eps in [0.5f64, 0.9] {
        let t_c = 1e-5;
        let eta = -eps.ln() / t_c;
        let w = std::f64::consts::PI / t_c;
        let wt = std::f64::consts::PI - (2.0 * eta * w / (w * w - eta * eta)).atan();
        let t = wt / w;
        let analytic = (-eta * t).exp() * (wt.cos() - eta / w * wt.sin()).abs();
        assert!(analytic > eps * 1.002, "the clipped model rebounds faster");
        let s = ImpactSetup::new(Target::Wall, Material::new(eps, 0.0, -1.0));
        let p = DemParams {
            clip_attractive: true,
            ..at(200.0)
        };
        let o = measure(&s, p).expect("impact runs");
        assert!(
            (o.eps / analytic - 1.0).abs() < 1e-4,
            "eps {eps}: {} vs {analytic}",
            o.eps
        );
    }
}

/// The contact's record carries the impulse and the energy lost: for a
/// head-on disk-disk impact, impulse m_ij (1 + eps') v and energy
/// m_ij v^2 (1 - eps'^2) / 2 with the realised eps'. The energy is a
/// sum over the kicks of impulse times mean velocity, exact for the
/// integrator: measured agreement 1e-15, bound 1e-12.
#[test]
fn the_record_carries_impulse_and_energy_lost() {
    let s = ImpactSetup::new(Target::Disk, Material::new(0.9, 0.5, 0.5));
    let o = measure(&s, at(50.0)).expect("impact runs");
    let m = scene::GLASS_DENSITY * std::f64::consts::PI * s.radius * s.radius;
    let m_ij = m / 2.0;
    let v = s.v_n;
    let j = m_ij * (1.0 + o.eps) * v;
    assert!(
        (o.contact.impulse.y / j - 1.0).abs() < 1e-9,
        "{} vs {j}",
        o.contact.impulse.y
    );
    let de = 0.5 * m_ij * v * v * (1.0 - o.eps * o.eps);
    assert!(
        (o.contact.energy_lost / de - 1.0).abs() < 1e-12,
        "{} vs {de}",
        o.contact.energy_lost
    );
    let rec = o.contact.record();
    assert_eq!(rec.time, o.contact.t_start);
    assert!((rec.normal.y - 1.0).abs() < 1e-12);
}
