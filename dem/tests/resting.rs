//! A disk resting on the bottom settles to the analytic overlap
//! `delta = m g / k_n`, `k_n = m (pi^2 + ln^2 eps_w) / t_c^2` (docs/model.md
//! section 6 with `m_ij = m_i` for a wall); and a column of disks carries
//! the weight above each contact.

use dem::{DemParams, Engine};
use scene::{Disk, Material, Partner, Rect, Scene, Vec2, Wall, GLASS_DENSITY, G_STANDARD};
use std::f64::consts::PI;

/// Released touching the floor, the disk oscillates about the equilibrium
/// and the dashpot (eps_w = 0.5: amplitude halves every t_c) damps it to
/// 2^-200 of the initial amplitude in 200 t_c. The static overlap of the
/// discrete scheme is the analytic one (at rest the dashpot is silent and
/// k delta = m g holds exactly), so the bound is round-off: the overlap
/// (1e-10 m) is a difference of positions of 5e-4 m, spaced 1.1e-19 m in
/// f64; bound 1e-17 m, a hundred spacings (1e-7 relative).
#[test]
fn disk_on_the_bottom_settles_to_m_g_over_k_n() {
    for eps_w in [0.5, 0.9] {
        let mut sc = Scene::new(Rect::new(Vec2::new(-0.01, 0.0), Vec2::new(0.01, 0.01)));
        sc.add_wall(Wall::floor("bottom", 0.0, Material::new(eps_w, 10.0, 0.5)));
        sc.add_disk(Disk::with_density(
            Vec2::new(0.0, 0.5e-3),
            0.5e-3,
            GLASS_DENSITY,
        ));
        let p = DemParams::default();
        let mut e = Engine::new(&sc, p).expect("valid");
        // eps_w = 0.9 damps by 0.9 per t_c: 0.9^2000 ~ 1e-92 after 2000 t_c.
        let n_tc = if eps_w == 0.5 { 200.0 } else { 2000.0 };
        e.run_until(n_tc * p.t_c, &mut ()).expect("finite");
        let m = sc.disks[0].mass;
        let k_n = m * (PI * PI + eps_w.ln().powi(2)) / (p.t_c * p.t_c);
        let k = e.wall_stiffness(0, 0).expect("spring-dashpot mode");
        assert!((k / k_n - 1.0).abs() < 1e-14, "{k} vs {k_n}");
        let expected = m * G_STANDARD / k_n;
        let c: Vec<_> = e.contacts().collect();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].partner, Partner::Wall(0));
        assert!(
            (c[0].overlap - expected).abs() < 1e-17,
            "eps_w {eps_w}: overlap {} vs m g / k_n = {expected}",
            c[0].overlap
        );
        // The contact force carries the weight (same relative bound).
        assert!((c[0].force.y / (m * G_STANDARD) - 1.0).abs() < 1e-7);
        assert!(e.snapshot().vel[0].length() < 1e-12);
    }
}

/// A column of five disks on the floor: the contact under disk k carries
/// the weight of the disks above it, so each overlap is
/// (number above) m g / k_n with k_n of that pair (m_ij = m/2 between equal
/// disks, m at the floor). The overlaps (2e-10 m) are differences of
/// positions of up to 5e-3 m, whose spacing in f64 is 9e-19 m: bound
/// 1e-16 m, a hundred such spacings.
#[test]
fn column_carries_the_weight_above() {
    let mut sc = Scene::new(Rect::new(Vec2::new(-0.01, 0.0), Vec2::new(0.01, 0.01)));
    sc.material = Material::new(0.5, 0.5, 0.5);
    sc.add_wall(Wall::floor("bottom", 0.0, Material::new(0.5, 0.5, 0.5)));
    let a = 0.5e-3;
    for k in 0..5 {
        sc.add_disk(Disk::with_density(
            Vec2::new(0.0, a + 2.0 * a * k as f64),
            a,
            GLASS_DENSITY,
        ));
    }
    let p = DemParams::default();
    let mut e = Engine::new(&sc, p).expect("valid");
    // The column's slowest mode is about sqrt(5) times slower than one
    // contact; 1000 t_c leaves it damped far below round-off.
    e.run_until(1000.0 * p.t_c, &mut ()).expect("finite");
    let m = sc.disks[0].mass;
    let kn_unit = (PI * PI + 0.5f64.ln().powi(2)) / (p.t_c * p.t_c);
    let contacts: Vec<_> = e.contacts().collect();
    assert_eq!(contacts.len(), 5);
    for c in contacts {
        let (above, m_ij) = match c.partner {
            Partner::Wall(_) => (5.0, m),
            Partner::Disk(j) => ((5 - j) as f64, m / 2.0),
        };
        let expected = above * m * G_STANDARD / (kn_unit * m_ij);
        assert!(
            (c.overlap - expected).abs() < 1e-16,
            "{:?}: overlap {} vs {expected}",
            c.partner,
            c.overlap
        );
    }
}
