//! A binary collision of two rough disks in both engines, against Walton's
//! rule in closed form (docs/model.md section 3).
//!
//! Disk 0 hits disk 1, at rest, off-centre; there is no gravity. The
//! event-driven engine applies Walton's rule exactly, so its contact
//! velocities after the impact are `-eps v_n` and `-beta v_t`; the
//! soft-contact DEM reaches them only in the limit of short contacts
//! (docs/dem.md).
//!
//! ```sh
//! cargo run --release --example binary_collision
//! ```

use scene::{Disk, Material, Rect, Scene, Snapshot, Vec2};

/// The relative velocity of the contact points along the unit normal `n`
/// from disk 0 to disk 1 (`v_n`, positive when approaching) and across it
/// (`v_t`).
fn contact_velocity(s: &Snapshot, n: Vec2) -> (f64, f64) {
    let t = Vec2::new(-n.y, n.x);
    // Each disk's contact point moves at v + w x (a n) (disk 0) and v - w x (a n)
    // (disk 1), with w x (a n) = a w t in the plane.
    let v = (s.vel[0] - s.vel[1]) + (s.radius[0] * s.spin[0] + s.radius[1] * s.spin[1]) * t;
    (v.dot(n), v.dot(t))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = 0.5e-3; // disk radius, m
    let mut scene = Scene::new(Rect::new(Vec2::new(-0.01, -0.01), Vec2::new(0.01, 0.01)));
    scene.gravity = Vec2::ZERO;
    scene.material = Material::new(0.9, 0.3, 0.4);
    // Disk 0 at 1 m/s towards disk 1, whose centre is 0.6 a off its path:
    // an impact at sin(psi) = 0.3 from head-on.
    // (The DEM's contact turns the line of centres a little while it lasts.)
    scene.add_disk(
        Disk::with_density(Vec2::new(-3.0 * a, 0.0), a, 2500.0).with_vel(Vec2::new(1.0, 0.0)),
    );
    scene.add_disk(Disk::with_density(Vec2::new(0.0, 0.6 * a), a, 2500.0));
    // The line of centres at contact: 2a long, 0.6 a across the path.
    let n = Vec2::new((4.0f64 - 0.36).sqrt(), 0.6) / 2.0;
    let before = contact_velocity(
        &ed::Engine::new(&scene, ed::EdParams::default())?.snapshot(),
        n,
    );
    let t_end = 4.0 * a / 1.0; // well after the impact at about a / (1 m/s)

    let mut ed = ed::Engine::new(&scene, ed::EdParams::default())?;
    ed.run_until(t_end, &mut ed::Recorder::default())?;
    let after_ed = contact_velocity(&ed.snapshot(), n);

    let params = dem::DemParams {
        t_c: 1e-7,
        ..Default::default()
    };
    let mut dem = dem::Engine::new(&scene, params)?;
    dem.run_until(t_end, &mut ())?;
    let after_dem = contact_velocity(&dem.snapshot(), n);

    // Walton's rule: eps in the normal direction, beta (sticking or
    // sliding, from the impact's own v_n and v_t) in the tangential one.
    let m = scene.material;
    let (beta, sliding) = ed::rules::tangential_restitution(&m, before.0.abs(), before.1.abs());
    let walton = (-m.eps * before.0, -beta * before.1);
    println!(
        "before the impact: v_n = {:+.6} m/s, v_t = {:+.6} m/s",
        before.0, before.1
    );
    println!(
        "Walton ({}): v_n = {:+.6}, v_t = {:+.6}",
        if sliding { "sliding" } else { "sticking" },
        walton.0,
        walton.1
    );
    println!(
        "ED:              v_n = {:+.6}, v_t = {:+.6}",
        after_ed.0, after_ed.1
    );
    println!(
        "DEM (t_c 1e-7 s): v_n = {:+.6}, v_t = {:+.6}",
        after_dem.0, after_dem.1
    );
    // The event-driven engine is Walton's rule to round-off.
    assert!((after_ed.0 - walton.0).abs() < 1e-12 && (after_ed.1 - walton.1).abs() < 1e-12);
    Ok(())
}
