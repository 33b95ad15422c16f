//! The TC model (docs/model.md section 4): with `t_c > 0` a collision is
//! elastic and smooth when either partner collided less than `t_c` ago; a
//! wall collision when the disk did (the wall has no memory).
//!
//! Set-up, no gravity, nearly all along x: disk A (spinning slowly) runs into disk B at
//! rest, B bounces off a wall and comes back to hit A again. The first
//! pair collision is the first for both, so it dissipates; the wall hit and
//! the second pair collision follow within `t_c`.

use ed::{EdParams, Engine, Recorder};
use scene::{Disk, Material, Partner, Rect, Scene, Vec2, Wall};

/// Disk A's spin, rad/s: small enough that the sticking impulse it causes
/// (tan psi = a w / |v_n| = 0.1) barely deflects the disks, so B comes back
/// to A after the wall.
const SPIN: f64 = 1.0;

fn scene() -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(1.0, 1.0)));
    s.gravity = Vec2::ZERO;
    s.material = Material::new(0.5, 0.3, 0.4);
    s.add_disk(
        Disk::new(Vec2::new(0.3, 0.5), 0.1, 1.0)
            .with_vel(Vec2::new(1.0, 0.0))
            .with_spin(SPIN),
    );
    s.add_disk(Disk::new(Vec2::new(0.6, 0.5), 0.1, 2.0));
    s.add_wall(Wall::vertical(
        "right",
        0.8,
        false,
        Material::new(0.7, 0.3, 0.4),
    ));
    s
}

fn run(t_c: f64) -> (Recorder, Engine) {
    let mut e = Engine::new(
        &scene(),
        EdParams {
            t_c,
            ..EdParams::default()
        },
    )
    .unwrap();
    let mut rec = Recorder::default();
    e.run_until(3.0, &mut rec).unwrap();
    (rec, e)
}

#[test]
fn second_collision_within_t_c_is_elastic_and_smooth() {
    let (rec, e) = run(10.0);
    let c = &rec.collisions;
    assert!(c.len() >= 3, "{c:?}");
    assert_eq!(c[0].partner, Partner::Disk(1));
    assert_eq!(c[1].partner, Partner::Wall(0));
    assert!(matches!(c[2].partner, Partner::Disk(_)));
    // First collision: head-on, m_ij = 2/3, v_n = -1, eps = 0.5; the spin
    // gives a tangential velocity and friction acts, so loss >= normal part
    // m_ij (1 - eps^2) v_n^2 / 2 = 0.25.
    assert!(c[0].energy_lost >= 0.25 - 1e-12, "{}", c[0].energy_lost);
    // Wall and second pair collision: within t_c of the last ones: no loss,
    // and no tangential impulse (smooth), so the impulse is along the normal.
    for k in [1, 2] {
        assert_eq!(c[k].energy_lost, 0.0, "collision {k}: {:?}", c[k]);
        // Zero up to the round-off of n x (c n), ~1e-16 of the impulse.
        let tangential = c[k].impulse.perp_dot(c[k].normal);
        assert!(
            tangential.abs() < 1e-14 * c[k].impulse.length(),
            "collision {k} has a tangential impulse"
        );
    }
    // Energy bookkeeping: the snapshot energy equals the initial energy less
    // the first collision's loss (the rest were elastic). Round-off only.
    let s = e.snapshot();
    let ke: f64 = (0..s.len())
        .map(|k| {
            0.5 * s.mass[k] * s.vel[k].length_squared()
                + 0.25 * s.mass[k] * s.radius[k].powi(2) * s.spin[k].powi(2)
        })
        .sum();
    let ke0 = 0.5 * 1.0 * 1.0 + 0.25 * 1.0 * 0.01 * SPIN * SPIN;
    let lost: f64 = c.iter().map(|r| r.energy_lost).sum();
    assert!((ke0 - lost - ke).abs() < 1e-12, "{ke0} - {lost} != {ke}");
    assert!((lost - c[0].energy_lost).abs() < 1e-15);
    // Both partners carry the time of their last collision.
    assert_eq!(
        e.last_collision_time(0),
        Some(
            c.iter()
                .rfind(|r| r.i == 0 || r.partner == Partner::Disk(0))
                .unwrap()
                .time
        )
    );
    assert_eq!(
        e.collision_count(1),
        c.iter()
            .filter(|r| r.i == 1 || r.partner == Partner::Disk(1))
            .count() as u64
    );
}

#[test]
fn without_tc_the_second_collision_dissipates() {
    let (rec, _) = run(0.0);
    let c = &rec.collisions;
    assert!(c.len() >= 3);
    assert!(c[1].energy_lost > 0.0 && c[2].energy_lost > 0.0, "{c:?}");
}
