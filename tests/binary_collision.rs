//! `binary-collision` at its default size (18 impact angles, 0 to 85 deg):
//! the event-driven engine applies Walton's rule to round-off, and the
//! DEM's deviations stay within what the soft-contact physics explains
//! (docs/model.md sections 3 and 6; docs/validation.md). Bounds carry their
//! reason; the measured values are quoted.

use compare::harness::{Comparison, Curve, MetricKind, Source};
use compare::scenario::binary_collision::{compute, BinaryCollisionParams};
use scene::Material;

fn curve<'a>(c: &'a Comparison, obs: &str, src: Source) -> &'a Curve {
    c.series("sweep")
        .and_then(|s| s.observable(obs))
        .and_then(|o| o.curve(src))
        .unwrap_or_else(|| panic!("{obs} {src} missing"))
}

fn cases() -> Vec<(&'static str, BinaryCollisionParams)> {
    vec![
        ("equal disks", BinaryCollisionParams::default()),
        (
            "unequal and spinning",
            BinaryCollisionParams {
                size_ratio: 2.0,
                w1: 100.0,
                w2: -50.0,
                ..BinaryCollisionParams::default()
            },
        ),
    ]
}

#[test]
fn event_driven_engine_is_walton_to_round_off() {
    for (name, p) in cases() {
        let c = compute(&p).unwrap();
        for obs in ["eps", "beta", "spin1", "spin2", "vt1", "rebound_angle"] {
            let m = c
                .metric(
                    "sweep",
                    obs,
                    Source::Ed,
                    Source::Analytic,
                    MetricKind::MaxRelErr,
                )
                .unwrap();
            // The same formula evaluated in another order: a few hundred
            // flops on numbers of order one relative to their scale, so
            // 1e-12 relative (measured at most 3e-14).
            assert!(m < 1e-12, "{name}: {obs} ED vs Walton {m:e}");
        }
    }
}

#[test]
fn dem_eps_is_its_normal_error_plus_the_turn_of_the_normal() {
    for (name, p) in cases() {
        let c = compute(&p).unwrap();
        let (dem, ed) = (curve(&c, "eps", Source::Dem), curve(&c, "eps", Source::Ed));
        let a_sum = 0.5e-3 * p.d1 * (1.0 + p.size_ratio);
        for ((&psi, &e_dem), &e_ed) in dem.x.iter().zip(&dem.y).zip(&ed.y) {
            let tan = psi.to_radians().tan();
            // 2e-4: the DEM's normal restitution error at t_c/dt = 50
            // (docs/dem.md; measured 4.4e-5 head-on). Plus the normal's
            // turn while the disks slide past each other,
            // v_t t_c / (a_1 + a_2), which mixes the tangential rebound
            // (of order v_t) into the first normal's frame: an eps change
            // of about tan(psi) times that angle (measured 0.0355 against
            // 0.0392 at 85 deg for equal disks, 0.0240 against 0.0263 for
            // a_2 = 2 a_1).
            let bound = 2e-4 + p.v_n * tan * tan * p.dem_t_c_s / a_sum;
            assert!(
                (e_dem - e_ed).abs() <= bound,
                "{name}: psi {psi}: DEM eps {e_dem} vs {e_ed}, bound {bound:e}"
            );
        }
    }
}

#[test]
fn dem_beta_sticks_near_beta0_and_slides_near_walton() {
    for (name, p) in cases() {
        let c = compute(&p).unwrap();
        let (dem, ed) = (
            curve(&c, "beta", Source::Dem),
            curve(&c, "beta", Source::Ed),
        );
        let stick = (Material::new(p.eps, p.mu, p.beta0).stick_tan_psi())
            .atan()
            .to_degrees();
        for ((&psi, &b_dem), &b_ed) in dem.x.iter().zip(&dem.y).zip(&ed.y) {
            if psi == 0.0 {
                continue;
            }
            let d = (b_dem - b_ed).abs();
            if psi < stick - 5.0 {
                // Stick: the Coulomb cap acts where F_n is small, at the
                // start and end of the contact (docs/dem.md, "Tangential
                // mapping"), and the step resolves those short slides at
                // t_c/dt = 50 only to about 0.006. Measured up to 0.0081
                // over onset phases gap_steps = 3.0 to 4.1 (0.0063 at the
                // default 3.25; with the former half-period mapping 0.0104
                // and 0.0089): bound 0.015, kept.
                assert!(d < 0.015, "{name}: psi {psi}: stick beta {b_dem} vs {b_ed}");
            } else if psi > stick + 5.0 {
                // Slip: Walton's Coulomb value up to the normal's turn
                // (docs/dem.md: within 1.1e-3 on a wall, where the normal
                // does not turn; measured 5.0e-3 at 85 deg between disks).
                assert!(d < 0.008, "{name}: psi {psi}: slip beta {b_dem} vs {b_ed}");
            }
        }
        // Spins follow from beta: the spin change is (1 + beta) v_t times
        // a constant, so its relative error is dbeta / (1 + beta), 0.019 at
        // 85 deg where 1 + beta = 0.26 (measured 0.0179 for disk 1).
        let m = c
            .metric(
                "sweep",
                "spin1",
                Source::Dem,
                Source::Ed,
                MetricKind::MaxRelErr,
            )
            .unwrap();
        assert!(m < 0.025, "{name}: spin1 {m}");
    }
}

#[test]
fn the_normal_turn_shrinks_with_t_c() {
    // eps at 85 deg is off by the normal's turn v_t t_c / (a_1 + a_2):
    // first order in t_c (measured 0.0355 at 1e-5 s, 0.00364 at 1e-6 s,
    // a ratio of 9.8; the normal error of 4e-5 is the floor).
    let at = |t_c: f64| {
        let p = BinaryCollisionParams {
            dem_t_c_s: t_c,
            native: false,
            ..BinaryCollisionParams::default()
        };
        compute(&p)
            .unwrap()
            .metric(
                "sweep",
                "eps",
                Source::Dem,
                Source::Ed,
                MetricKind::MaxAbsErr,
            )
            .unwrap()
    };
    let (coarse, fine) = (at(1e-5), at(1e-6));
    assert!(coarse / fine > 7.0, "{coarse} -> {fine}");
}

#[test]
fn stick_bound_holds_over_onset_phases() {
    // Where in a time step the contact begins moves the DEM's stick beta
    // by up to 0.0081 (gap_steps 3.0 to 4.1, measured; 0.0073 of it at
    // 60 deg, just below the transition); the 0.015 bound of
    // dem_beta_sticks_near_beta0_and_slides_near_walton must hold at any
    // phase.
    for k in 0..=16 {
        let p = BinaryCollisionParams {
            gap_steps: 3.0 + k as f64 / 16.0,
            native: false,
            ..BinaryCollisionParams::default()
        };
        let c = compute(&p).unwrap();
        let (dem, ed) = (
            curve(&c, "beta", Source::Dem),
            curve(&c, "beta", Source::Ed),
        );
        for ((&psi, &b_dem), &b_ed) in dem.x.iter().zip(&dem.y).zip(&ed.y) {
            if psi > 0.0 && psi < 58.0 {
                assert!(
                    (b_dem - b_ed).abs() < 0.015,
                    "gap_steps {}: psi {psi}: {b_dem} vs {b_ed}",
                    p.gap_steps
                );
            }
        }
    }
}

#[test]
fn converge_separates_the_normal_turn_from_the_documented_floor() {
    // compare converge binary-collision --tc 1e-5,1e-6,1e-7,1e-8
    // --set native=false (docs/dem.md, "Tangential mapping"; 0.2 s).
    use compare::converge::Convergence;
    let s = compare::scenario::find("binary-collision").unwrap();
    let out = std::env::temp_dir().join(format!("bc-converge-{}", std::process::id()));
    let set = vec![("native".to_string(), "false".to_string())];
    let c = Convergence::run(s.as_ref(), &set, &[1e-5, 1e-6, 1e-7, 1e-8], &out, &()).unwrap();
    let csv = std::fs::read_to_string(out.join("converge.csv")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    assert!(
        csv.contains(",order,head_order,tail_order,plateau"),
        "{csv}"
    );
    let o = |obs: &str| {
        c.orders
            .iter()
            .find(|o| o.observable == obs && o.kind == MetricKind::MaxAbsErr)
            .unwrap()
    };
    // eps: the normal's turn, first order in t_c (measured order 0.89,
    // head 0.99, tail 0.70 as it nears the normal law's own time-step
    // error 4.4e-5 at t_c/dt = 50). Bounds: order above 0.75, tail above
    // 0.5, well clear of the plateau's 0.25.
    let eps = o("eps");
    assert!(eps.order > 0.75 && eps.tail_order > 0.5, "{eps:?}");
    assert_eq!(eps.plateau, Some(false));
    // beta and what follows from it: the scale-free floor, reached from
    // t_c = 1e-6 s on (measured tail orders within 0.002 of 0).
    for obs in ["beta", "spin1", "spin2", "vt1", "rebound_angle"] {
        assert_eq!(o(obs).plateau, Some(true), "{obs}: {:?}", o(obs));
    }
    // The floor's size: the transition floor at 60 deg, 0.0047 at
    // t_c/dt -> infinity, plus the step's share at t_c/dt = 50 and this
    // onset phase (measured 0.00701 at 1e-7 and 1e-8 s; 0.0034 to 0.0073
    // over onset phases). Bounds: that phase range widened by 5e-4; the
    // two smallest t_c agree to 1e-4 (self-similar; measured 2e-6, the
    // normal's turn at 1e-7 s).
    let b = &o("beta").values;
    assert!(b[3] > 0.0029 && b[3] < 0.0078, "beta floor {}", b[3]);
    assert!((b[2] - b[3]).abs() < 1e-4, "{b:?}");
}
