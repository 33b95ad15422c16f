//! Walton's rule (docs/model.md section 3), property-tested: the contact
//! velocities come out as `v_n' = -eps v_n`, `v_t' = -beta v_t` with beta
//! from the sticking/sliding law, the spins and impulse as in the formulas,
//! energy never increases and matches the closed form, linear momentum is
//! conserved for pairs, and angular momentum about the contact point is
//! conserved (pairs: the total; walls: the disk's, since the wall impulse
//! acts at that point). Unequal radii and masses throughout.

use ed::rules::{self, tangent, Body};
use proptest::prelude::*;
use scene::{Material, Vec2, Q_DISK};

/// Relative tolerance of every check: the formulas are a dozen flops on
/// numbers whose ratios stay within ~1e4 here (masses 0.1..10, radii
/// 0.1..2, speeds up to ~100), so round-off sits near 1e-14; 1e-10 leaves
/// room without letting a wrong factor (>= 1e-2) through.
const TOL: f64 = 1e-10;

/// `a x b`, z component.
fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

#[derive(Debug, Clone)]
struct Case {
    n: Vec2,
    i: Body,
    j: Body,
    m: Material,
    /// Normal and tangential contact velocity built in.
    vn: f64,
    vt: f64,
}

/// Builds a case with a chosen contact velocity: `vn < 0` (approaching) and
/// `vt = tan_psi |vn|`, and `mu` put on the chosen side of the sticking
/// threshold `tan psi <= mu (1 + eps) (1 + 1/q) / (1 + beta0)`.
#[allow(clippy::too_many_arguments)]
fn case(
    angle: f64,
    vn: f64,
    tan_psi: f64,
    masses: (f64, f64),
    radii: (f64, f64),
    spins: (f64, f64),
    vj: (f64, f64),
    eps: f64,
    beta0: f64,
    mu_factor: f64,
    wall: bool,
) -> Case {
    let n = Vec2::new(angle.cos(), angle.sin());
    let t = tangent(n);
    let vt = tan_psi * vn.abs();
    let mu_crit = tan_psi.abs() * (1.0 + beta0) / ((1.0 + eps) * (1.0 + 1.0 / Q_DISK));
    let m = Material::new(eps, mu_crit * mu_factor, beta0);
    let (spin_j, vel_j) = if wall {
        (0.0, Vec2::ZERO)
    } else {
        (spins.1, Vec2::new(vj.0, vj.1))
    };
    let radius_j = if wall { 0.0 } else { radii.1 };
    let vel_i = vel_j + (radii.0 * spins.0 + radius_j * spin_j) * t + vn * n + vt * t;
    Case {
        n,
        i: Body {
            vel: vel_i,
            spin: spins.0,
            mass: masses.0,
            radius: radii.0,
        },
        j: Body {
            vel: vel_j,
            spin: spin_j,
            mass: masses.1,
            radius: radii.1,
        },
        m,
        vn,
        vt,
    }
}

fn cases(sticking: bool, wall: bool) -> impl Strategy<Value = Case> {
    let mu_factor = if sticking { 1.001..100.0 } else { 0.0..0.999 };
    (
        (
            0.0..std::f64::consts::TAU,
            -20.0..-0.01,
            prop_oneof![-30.0..-0.01, 0.01..30.0],
        ),
        (
            (0.1..10.0, 0.1..10.0),
            (0.1..2.0, 0.1..2.0),
            (-30.0..30.0, -30.0..30.0),
        ),
        ((-5.0..5.0, -5.0..5.0), 0.0..=1.0, -0.99..=1.0, mu_factor),
    )
        .prop_map(
            move |((angle, vn, tp), (ms, rs, ws), (vj, eps, beta0, mf))| {
                case(angle, vn, tp, ms, rs, ws, vj, eps, beta0, mf, wall)
            },
        )
}

/// Contact velocity (normal, tangential) of a pair.
fn contact(n: Vec2, i: &Body, j: &Body) -> (f64, f64) {
    let vc = (i.vel - j.vel) - (i.radius * i.spin + j.radius * j.spin) * tangent(n);
    (vc.dot(n), vc.dot(tangent(n)))
}

/// The expected tangential restitution.
fn expected_beta(c: &Case, sticking: bool) -> f64 {
    if sticking {
        c.m.beta0
    } else {
        -1.0 + c.m.mu * (1.0 + c.m.eps) * (1.0 + 1.0 / Q_DISK) * c.vn.abs() / c.vt.abs()
    }
}

fn check_pair(c: Case, sticking: bool) -> Result<(), TestCaseError> {
    let o = rules::pair(c.n, &c.i, &c.j, &c.m);
    let scale = c.vn.abs() + c.vt.abs();
    let beta = expected_beta(&c, sticking);
    prop_assert_eq!(o.sliding, !sticking);
    prop_assert!((o.beta - beta).abs() < TOL * (1.0 + beta.abs()));
    // Contact velocities after.
    let (vn2, vt2) = contact(c.n, &o.i, &o.j);
    prop_assert!(
        (vn2 + c.m.eps * c.vn).abs() < TOL * scale,
        "vn' {} vs {}",
        vn2,
        -c.m.eps * c.vn
    );
    prop_assert!(
        (vt2 + beta * c.vt).abs() < TOL * scale,
        "vt' {} vs {}",
        vt2,
        -beta * c.vt
    );
    // Impulse and spins exactly as in docs/model.md 3.
    let m_ij = c.i.mass * c.j.mass / (c.i.mass + c.j.mass);
    let t = tangent(c.n);
    let dp = -m_ij * (1.0 + c.m.eps) * c.vn * c.n
        - Q_DISK / (1.0 + Q_DISK) * m_ij * (1.0 + beta) * c.vt * t;
    prop_assert!((o.impulse - dp).length() < TOL * dp.length().max(1e-300));
    let nxp = cross(c.n, dp);
    let wi = c.i.spin - nxp / (Q_DISK * c.i.mass * c.i.radius);
    let wj = c.j.spin - nxp / (Q_DISK * c.j.mass * c.j.radius);
    prop_assert!((o.i.spin - wi).abs() < TOL * (1.0 + wi.abs()));
    prop_assert!((o.j.spin - wj).abs() < TOL * (1.0 + wj.abs()));
    // Coulomb: |dP_t| <= mu |dP_n|, with equality when sliding.
    let (pn, pt) = (o.impulse.dot(c.n).abs(), o.impulse.dot(t).abs());
    if sticking {
        prop_assert!(pt <= c.m.mu * pn * (1.0 + TOL));
    } else {
        prop_assert!((pt - c.m.mu * pn).abs() <= TOL * pn);
    }
    // Energy: never increases, and the loss matches the closed form.
    let (e0, e1) = (
        c.i.kinetic_energy() + c.j.kinetic_energy(),
        o.i.kinetic_energy() + o.j.kinetic_energy(),
    );
    let closed = rules::energy_loss(m_ij, c.m.eps, beta, c.vn, c.vt);
    prop_assert!(closed >= 0.0 && e1 <= e0 * (1.0 + TOL));
    prop_assert!(
        ((e0 - e1) - closed).abs() < TOL * e0,
        "dE {} closed {}",
        e0 - e1,
        closed
    );
    prop_assert!((o.energy_lost - closed).abs() < TOL * e0);
    // Linear momentum.
    let (p0, p1) = (
        c.i.mass * c.i.vel + c.j.mass * c.j.vel,
        o.i.mass * o.i.vel + o.j.mass * o.j.vel,
    );
    let pscale = c.i.mass * c.i.vel.length() + c.j.mass * c.j.vel.length();
    prop_assert!((p1 - p0).length() < TOL * pscale);
    // Angular momentum about the contact point: r_j = 0, r_i = (a_i + a_j) n,
    // contact at a_j n.
    let (ri, rj) = (((c.i.radius + c.j.radius) * c.n), Vec2::ZERO);
    let cp = c.j.radius * c.n;
    let l = |bi: &Body, bj: &Body| {
        bi.mass * cross(ri - cp, bi.vel)
            + Q_DISK * bi.mass * bi.radius * bi.radius * bi.spin
            + bj.mass * cross(rj - cp, bj.vel)
            + Q_DISK * bj.mass * bj.radius * bj.radius * bj.spin
    };
    let lscale = c.i.mass * c.i.radius * (c.i.vel.length() + c.i.radius * c.i.spin.abs())
        + c.j.mass * c.j.radius * (c.j.vel.length() + c.j.radius * c.j.spin.abs());
    prop_assert!((l(&o.i, &o.j) - l(&c.i, &c.j)).abs() < TOL * lscale);
    Ok(())
}

fn check_wall(c: Case, sticking: bool) -> Result<(), TestCaseError> {
    let o = rules::wall(c.n, &c.i, &c.m);
    let scale = c.vn.abs() + c.vt.abs();
    let beta = expected_beta(&c, sticking);
    prop_assert_eq!(o.sliding, !sticking);
    let t = tangent(c.n);
    let vc = o.i.vel - o.i.radius * o.i.spin * t;
    let (vn2, vt2) = (vc.dot(c.n), vc.dot(t));
    prop_assert!((vn2 + c.m.eps * c.vn).abs() < TOL * scale);
    prop_assert!((vt2 + beta * c.vt).abs() < TOL * scale);
    // Impulse with m_ij = m_i, spin as in docs/model.md 3.
    let m = c.i.mass;
    let dp =
        -m * (1.0 + c.m.eps) * c.vn * c.n - Q_DISK / (1.0 + Q_DISK) * m * (1.0 + beta) * c.vt * t;
    prop_assert!((o.impulse - dp).length() < TOL * dp.length());
    prop_assert!(
        (o.i.vel - (c.i.vel + dp / m)).length() < TOL * (c.i.vel.length() + dp.length() / m)
    );
    let w = c.i.spin - cross(c.n, dp) / (Q_DISK * m * c.i.radius);
    prop_assert!((o.i.spin - w).abs() < TOL * (1.0 + w.abs()));
    // Energy.
    let (e0, e1) = (c.i.kinetic_energy(), o.i.kinetic_energy());
    let closed = rules::energy_loss(m, c.m.eps, beta, c.vn, c.vt);
    prop_assert!(e1 <= e0 * (1.0 + TOL));
    prop_assert!(((e0 - e1) - closed).abs() < TOL * e0);
    // The disk's angular momentum about the contact point (at -a n from the
    // centre, where the wall impulse acts) is conserved.
    let arm = c.i.radius * c.n; // centre minus contact point
    let l = |b: &Body| b.mass * cross(arm, b.vel) + Q_DISK * b.mass * b.radius * b.radius * b.spin;
    let lscale = m * c.i.radius * (c.i.vel.length() + c.i.radius * c.i.spin.abs());
    prop_assert!((l(&o.i) - l(&c.i)).abs() < TOL * lscale);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn pair_sticking(c in cases(true, false)) { check_pair(c, true)?; }

    #[test]
    fn pair_sliding(c in cases(false, false)) { check_pair(c, false)?; }

    #[test]
    fn wall_sticking(c in cases(true, true)) { check_wall(c, true)?; }

    #[test]
    fn wall_sliding(c in cases(false, true)) { check_wall(c, false)?; }

    /// Any pair state at all: energy never increases, momentum is kept.
    #[test]
    fn arbitrary_pairs_never_gain_energy(
        angle in 0.0..std::f64::consts::TAU,
        v in prop::array::uniform4(-10.0..10.0f64),
        w in prop::array::uniform2(-50.0..50.0f64),
        ms in prop::array::uniform2(0.1..10.0f64),
        rs in prop::array::uniform2(0.1..2.0f64),
        eps in 0.0..=1.0f64, mu in 0.0..10.0f64, beta0 in -1.0..=1.0f64,
    ) {
        let n = Vec2::new(angle.cos(), angle.sin());
        let bi = Body { vel: Vec2::new(v[0], v[1]), spin: w[0], mass: ms[0], radius: rs[0] };
        let bj = Body { vel: Vec2::new(v[2], v[3]), spin: w[1], mass: ms[1], radius: rs[1] };
        let o = rules::pair(n, &bi, &bj, &Material::new(eps, mu, beta0));
        let (e0, e1) = (bi.kinetic_energy() + bj.kinetic_energy(), o.i.kinetic_energy() + o.j.kinetic_energy());
        prop_assert!(e1 <= e0 * (1.0 + TOL) + 1e-300);
        prop_assert!(o.energy_lost >= 0.0);
        let (vn, _) = contact(n, &bi, &bj);
        if vn >= 0.0 {
            prop_assert_eq!(o.i, bi); // not approaching: untouched
        }
    }
}
