//! The rapier-native mode (docs/model.md section 7): rapier's own impulse
//! solver, restitution and friction coefficients, contact softness made
//! stiff, on the binary collisions of the spring-dashpot tests. It reports
//! realised eps and beta, whatever they are: that is the measurement.
//!
//! Measured at the default step (t_c / 50 = 2e-7 s), eps = 0.9, mu = 0.5,
//! beta0 = 0.5 (rapier has no beta0), 1 mm glass disks at v_n = 0.1 m/s:
//!
//! | target | tan psi | eps    | beta    | Walton beta |
//! |--------|---------|--------|---------|-------------|
//! | wall   | 0       | 0.9000 | -       | -           |
//! | wall   | 0.5     | 0.9000 | 0.0000  | 0.5         |
//! | wall   | 3       | 0.9000 | -0.5000 | -0.05       |
//! | disk   | 0       | 0.9000 | -       | -           |
//! | disk   | 0.5     | 0.9000 | -0.0001 | 0.5         |
//! | disk   | 3       | 0.8991 | -0.5004 | -0.05       |
//!
//! Restitution is a velocity target, met exactly in a one-step impact; in
//! stick the friction impulse stops the contact point (beta = 0, not
//! beta0); in slip the friction impulse is mu times the normal impulse but
//! without the rotational factor (1 + 1/q) of a disk: beta = -1 +
//! mu (1 + eps) / tan psi = -0.683 would be a point mass, the measured -0.5
//! sits between.

use dem::impact::{measure, ImpactOutcome, ImpactSetup, Target};
use dem::{DemMode, DemParams};
use scene::Material;

const M: Material = Material::new(0.9, 0.5, 0.5);

fn native(target: Target, tan_psi: f64) -> ImpactOutcome {
    let s = ImpactSetup::new(target, M).with_tangential(0.1 * tan_psi);
    let p = DemParams {
        mode: DemMode::RapierNative,
        ..Default::default()
    };
    measure(&s, p).expect("the native mode runs a binary collision")
}

#[test]
fn binary_collisions_report_realised_eps_and_beta() {
    for target in [Target::Wall, Target::Disk] {
        let head_on = native(target, 0.0);
        // rapier's restitution is a velocity target: met to 1e-3 in a
        // binary impact (measured 0.9000 and 0.9000).
        assert!(
            (head_on.eps - M.eps).abs() < 1e-3,
            "{target:?}: eps {}",
            head_on.eps
        );
        assert!(head_on.beta.is_nan(), "no tangential motion, no beta");
        // The contact lasts a step or two, not t_c: a rigid impulse.
        assert!(
            head_on.contact.steps <= 2,
            "{target:?}: {} steps",
            head_on.contact.steps
        );

        // Stick: rapier's friction stops the contact point, beta = 0 (bound
        // 0.01 for the solver's iterations; measured 1e-4).
        let stick = native(target, 0.5);
        assert!(stick.beta.abs() < 0.01, "{target:?}: beta {}", stick.beta);

        // Slip: a realised beta inside the physical range, far from
        // Walton's -0.05 (measured -0.500 and -0.500).
        let slip = native(target, 3.0);
        assert!(
            (-1.0..=1.0).contains(&slip.beta),
            "{target:?}: beta {}",
            slip.beta
        );
        assert!(
            (slip.beta - (-0.5)).abs() < 0.01,
            "{target:?}: beta {}",
            slip.beta
        );
        assert!((0.0..=1.0).contains(&slip.eps));
    }
}

/// The native mode's record of a binary collision: impulse m_ij (1 + eps) v
/// on the normal and the energy the pair lost, from the bodies' states
/// before and after (exact for an isolated contact, round-off bound 1e-9).
#[test]
fn native_records_impulse_and_energy() {
    let o = native(Target::Disk, 0.0);
    let s = ImpactSetup::new(Target::Disk, M);
    let m = scene::GLASS_DENSITY * std::f64::consts::PI * s.radius * s.radius;
    let m_ij = m / 2.0;
    let j = m_ij * (1.0 + o.eps) * s.v_n;
    assert!(
        (o.contact.impulse.y / j - 1.0).abs() < 1e-9,
        "{} vs {j}",
        o.contact.impulse.y
    );
    let de = 0.5 * m_ij * s.v_n * s.v_n * (1.0 - o.eps * o.eps);
    assert!(
        (o.contact.energy_lost / de - 1.0).abs() < 1e-9,
        "{} vs {de}",
        o.contact.energy_lost
    );
}
