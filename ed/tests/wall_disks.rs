//! Rough walls in the ED engine: immobile disks of infinite mass and moment
//! of inertia with their wall's material (docs/model.md section 3).
//!
//! - one collision against the closed form of Walton's rule with
//!   `m_ij = m_i` (sticking and sliding, unequal radii, with and without
//!   gravity), reported as a collision with the wall;
//! - an elastic smooth disk bouncing among wall disks conserves energy
//!   over thousands of bounces and never overlaps them, with and without
//!   gravity, also across a periodic boundary;
//! - a dense dissipative pile with the TC model in a pipe lined with wall
//!   disks: no overlap with a wall disk at any sample, no disk behind a
//!   row, the wall disks bit-unchanged;
//! - removing a wall removes its wall disks.

mod common;

use ed::{EdParams, Engine, EventKind, Neighbours, Recorder};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Partner, Periodic, Rect, Scene, Vec2, Wall, WallDisk, Q_DISK};

/// Walton's rule for a disk against an immobile partner, written out from
/// docs/model.md section 3 with `m_ij = m_i` and `a_j w_j = 0` (independent of
/// `ed::rules`): returns `(v', w')`.
fn walton_fixed(n: Vec2, v: Vec2, w: f64, a: f64, m: Material) -> (Vec2, f64) {
    let t = Vec2::new(-n.y, n.x);
    let vc = v - a * w * t;
    let vn = vc.dot(n) * n;
    let vt = vc - vn;
    let q = Q_DISK;
    let beta = if vt.length() == 0.0 {
        m.beta0
    } else {
        m.beta0
            .min(-1.0 + m.mu * (1.0 + m.eps) * (1.0 + 1.0 / q) * vn.length() / vt.length())
    };
    let mass = 1.0;
    let dp = -mass * (1.0 + m.eps) * vn - (q / (1.0 + q)) * mass * (1.0 + beta) * vt;
    let nxdp = n.x * dp.y - n.y * dp.x;
    (v + dp / mass, w - nxdp / (q * mass * a))
}

/// One disk (radius `a`, unit mass) at `r0` with `v0`, `w0`, one wall disk
/// (radius `b`) at the origin lining a far wall of material `m`.
fn single(a: f64, b: f64, r0: Vec2, v0: Vec2, w0: f64, m: Material, g: Vec2) -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::splat(-10.0), Vec2::splat(10.0)));
    s.gravity = g;
    s.add_wall(Wall::floor("far floor", -9.0, m));
    s.add_wall_disk(WallDisk::new(Vec2::ZERO, b, 0));
    s.add_disk(Disk::new(r0, a, 1.0).with_vel(v0).with_spin(w0));
    s
}

fn first_collision(s: &Scene) -> (Engine, ed::Event, scene::CollisionRecord) {
    let mut e = Engine::new(s, EdParams::default()).unwrap();
    let mut rec = Recorder::default();
    loop {
        let ev = e.step(&mut rec).unwrap().expect("a collision must come");
        if let EventKind::Wall { .. } = ev.kind {
            return (e, ev, rec.collisions[0]);
        }
    }
}

#[test]
fn one_collision_matches_the_closed_form_sticking_and_sliding() {
    // Unequal radii a = 0.3, b = 0.7; the disk comes from the left at unit
    // speed, offset by y0, so it hits at an angle.
    let (a, b) = (0.3, 0.7);
    let m = Material::new(0.8, 0.4, 0.35);
    // tan psi <= mu (1 + eps) 3 / (1 + beta0) = 1.6 sticks (docs/model.md
    // section 3); the spin adds a w to the tangential contact speed.
    for (y0, w0, sticking) in [(0.1, 0.0, true), (0.3, 1.0, true), (0.85, -20.0, false)] {
        let r0 = Vec2::new(-3.0, y0);
        let v0 = Vec2::new(1.0, 0.0);
        let (e, ev, rec) = first_collision(&single(a, b, r0, v0, w0, m, Vec2::ZERO));
        // Contact time: x(t) = -3 + t at |(x, y0)| = a + b.
        let s: f64 = a + b;
        let t_hit = 3.0 - (s * s - y0 * y0).sqrt();
        assert!((ev.time - t_hit).abs() < 1e-14, "{} {t_hit}", ev.time);
        assert_eq!(rec.partner, Partner::Wall(0));
        let n = Vec2::new(-(s * s - y0 * y0).sqrt(), y0) / s;
        assert!((rec.normal - n).length() < 1e-14);
        let (v1, w1) = walton_fixed(n, v0, w0, a, m);
        let snap = e.snapshot();
        // Same formula, other arithmetic: a few ulps of the unit speeds.
        assert!((snap.vel[0] - v1).length() < 1e-14, "{} {v1}", snap.vel[0]);
        assert!((snap.spin[0] - w1).abs() < 1e-13, "{} {w1}", snap.spin[0]);
        // Sticking or sliding as the impact angle says.
        let t = Vec2::new(-n.y, n.x);
        let vc = v0 - a * w0 * t;
        let tan_psi = vc.dot(t).abs() / vc.dot(n).abs();
        assert_eq!(tan_psi <= 0.4 * 1.8 * 3.0 / 1.35, sticking, "{tan_psi}");
        // The energy lost is the kinetic energy's drop (I = q m a^2).
        let ke = |v: Vec2, w: f64| 0.5 * v.length_squared() + 0.5 * Q_DISK * a * a * w * w;
        assert!((rec.energy_lost - (ke(v0, w0) - ke(v1, w1))).abs() < 1e-14);
        assert_eq!(e.stats().wall_disk_collisions, 1);
        assert_eq!(e.wall_disks()[0].pos, Vec2::ZERO);
    }
}

#[test]
fn a_disk_dropped_onto_a_wall_disk_matches_the_closed_form() {
    // From rest at height h above the wall disk's centre, offset dx:
    // contact when h - g t^2 / 2 = sqrt(s^2 - dx^2).
    let (a, b, h, dx) = (0.2, 0.5, 2.0, 0.3);
    let g = 9.81;
    let m = Material::new(0.9, 0.5, 0.4);
    let s = Scene::clone(&single(
        a,
        b,
        Vec2::new(dx, h),
        Vec2::ZERO,
        0.0,
        m,
        Vec2::new(0.0, -g),
    ));
    let (e, ev, rec) = first_collision(&s);
    let sy: f64 = ((a + b) * (a + b) - dx * dx).sqrt();
    let t_hit = (2.0 * (h - sy) / g).sqrt();
    // The quartic is refined to round-off of the gap: 1e-14 s here.
    assert!((ev.time - t_hit).abs() < 1e-14, "{} {t_hit}", ev.time);
    let n = Vec2::new(dx, sy) / (a + b);
    assert!((rec.normal - n).length() < 1e-13);
    let (v1, w1) = walton_fixed(n, Vec2::new(0.0, -g * t_hit), 0.0, a, m);
    let snap = e.snapshot();
    // Relative to the impact speed g t ~ 5 m/s: a few ulps.
    assert!((snap.vel[0] - v1).length() < 1e-13, "{} {v1}", snap.vel[0]);
    assert!((snap.spin[0] - w1).abs() < 1e-12);
}

/// A box `[0, w] x [0, h]` (periodic in x if asked, else with side walls),
/// every flat wall lined with touching wall disks of radius `b` centred on
/// it, and `n` elastic smooth disks inside.
fn lined_box(w: f64, h: f64, b: f64, n: usize, periodic_x: bool, seed: u64) -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(w, h)));
    s.material = Material::ELASTIC_SMOOTH;
    s.periodic = Periodic {
        x: periodic_x,
        y: false,
    };
    let m = Material::ELASTIC_SMOOTH;
    let floor = s.add_wall(Wall::floor("floor", 0.0, m));
    let top = s.add_wall(Wall::new(
        "top",
        Vec2::new(0.0, h),
        Vec2::NEG_Y,
        m,
        scene::WallRole::Side,
    ));
    let nx = (w / (2.0 * b)).round() as usize;
    for k in 0..nx {
        let x = (k as f64 + 0.5) * w / nx as f64;
        s.add_wall_disk(WallDisk::new(Vec2::new(x, 0.0), b, floor));
        s.add_wall_disk(WallDisk::new(Vec2::new(x, h), b, top));
    }
    if !periodic_x {
        let left = s.add_wall(Wall::vertical("left", 0.0, true, m));
        let right = s.add_wall(Wall::vertical("right", w, false, m));
        let ny = (h / (2.0 * b)).round() as usize;
        for k in 0..ny {
            let y = (k as f64 + 0.5) * h / ny as f64;
            s.add_wall_disk(WallDisk::new(Vec2::new(0.0, y), b, left));
            s.add_wall_disk(WallDisk::new(Vec2::new(w, y), b, right));
        }
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let a = 0.3 * b;
    while s.disks.len() < n {
        let p = Vec2::new(
            rng.random_range(3.0 * b..w - 3.0 * b),
            rng.random_range(3.0 * b..h - 3.0 * b),
        );
        if s.disks.iter().all(|d| (d.pos - p).length() > 2.5 * a) {
            let v = Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            s.add_disk(Disk::new(p, a, 1.0).with_vel(v));
        }
    }
    s
}

fn total_energy(s: &scene::Snapshot, g: Vec2) -> f64 {
    common::energy(s)
        - (0..s.len())
            .map(|k| s.mass[k] * g.dot(s.pos[k]))
            .sum::<f64>()
}

fn bounce_in_lined_box(g: Vec2, periodic_x: bool) {
    for neighbours in [Neighbours::CellList, Neighbours::List { shell: 0.1 }] {
        bounce_in_lined_box_with(g, periodic_x, neighbours);
    }
}

fn bounce_in_lined_box_with(g: Vec2, periodic_x: bool, neighbours: Neighbours) {
    let mut s = lined_box(6.0, 6.0, 0.5, 3, periodic_x, 4);
    s.gravity = g;
    let params = EdParams {
        neighbours,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    let e0 = total_energy(&e.snapshot(), g);
    let mut worst = 0.0f64;
    let mut worst_overlap = 0.0f64;
    while e.stats().wall_disk_collisions < 5_000 {
        let ev = e.step(&mut ()).unwrap().unwrap();
        if matches!(ev.kind, EventKind::Wall { .. } | EventKind::Pair { .. }) {
            let en = total_energy(&e.snapshot(), g);
            worst = worst.max(((en - e0) / e0).abs());
            let o = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
            worst_overlap = worst_overlap.max(o);
        }
    }
    // 5000 elastic smooth bounces, each exact up to round-off (~1e-16
    // relative per collision, a random walk of a few 1e-15): 1e-10 leaves
    // room for the potential energy's cancellation with gravity.
    assert!(
        worst < 1e-10,
        "energy drift {worst:e} (g {g}, periodic {periodic_x})"
    );
    // Contacts are found to round-off: 1e-9 of the contact distance, as in
    // collapse.rs (a missed event would be of order 1).
    assert!(worst_overlap < 1e-9, "overlap {worst_overlap:e}");
    // The disks stayed inside the rows (wall disks touch: no gap).
    for p in e.snapshot().pos {
        assert!(p.y > 0.5 && p.y < 5.5, "{p}");
        if !periodic_x {
            assert!(p.x > 0.5 && p.x < 5.5, "{p}");
        }
    }
    // Wall disks bit-unchanged.
    for (k, d) in e.wall_disks().iter().enumerate() {
        assert_eq!(
            d.pos.to_array().map(f64::to_bits),
            s.wall_disks[k].pos.to_array().map(f64::to_bits)
        );
    }
}

#[test]
fn elastic_disks_among_wall_disks_conserve_energy_without_gravity() {
    bounce_in_lined_box(Vec2::ZERO, false);
}

#[test]
fn elastic_disks_among_wall_disks_conserve_energy_with_gravity() {
    bounce_in_lined_box(Vec2::new(0.0, -1.0), false);
}

#[test]
fn elastic_disks_among_wall_disks_conserve_energy_periodic_in_x() {
    bounce_in_lined_box(Vec2::new(0.0, -1.0), true);
}

fn dense_lined_pipe_run(nx: usize, ny: usize, t_end: f64, samples: usize) {
    dense_lined_pipe_run_with(nx, ny, t_end, samples, Neighbours::Auto);
}

fn dense_lined_pipe_run_with(
    nx: usize,
    ny: usize,
    t_end: f64,
    samples: usize,
    neighbours: Neighbours,
) {
    let s = common::lined_pipe(nx, ny, 21);
    s.validate().unwrap();
    let params = EdParams {
        t_c: 1e-5,
        neighbours,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    let width = s.domain.max.x;
    let b = 0.5e-3;
    let mut worst = 0.0f64;
    for k in 1..=samples {
        e.run_until(t_end * k as f64 / samples as f64, &mut ())
            .unwrap();
        for o in e.check() {
            // Any overlap at all with a wall disk (partner a wall with a
            // contact distance above the disk's own radius) or a flat wall
            // fails; pairs may touch within round-off.
            worst = worst.max(o.relative());
        }
        for (i, p) in e.snapshot().pos.iter().enumerate() {
            // In front of every row: the rows are touching wall disks of
            // radius b centred on the walls, so a centre with x <= b (or
            // x >= width - b, y <= b) is behind one.
            assert!(
                p.x > b && p.x < width - b && p.y > b,
                "disk {i} behind a row at {p} (t = {})",
                e.time()
            );
        }
    }
    // 1e-9 of the contact distance, as in collapse.rs: round-off is ~1e-15,
    // a missed wall-disk contact would be of order 1.
    assert!(worst < 1e-9, "overlap {worst:e}");
    let st = e.stats();
    // The pile reached the rough walls and rattles on them.
    assert!(st.wall_disk_collisions > 1_000, "{st:?}");
    for (k, d) in e.wall_disks().iter().enumerate() {
        assert_eq!(d.pos.x.to_bits(), s.wall_disks[k].pos.x.to_bits());
        assert_eq!(d.pos.y.to_bits(), s.wall_disks[k].pos.y.to_bits());
        assert_eq!(d.wall, s.wall_disks[k].wall);
    }
}

#[test]
fn dense_dissipative_pile_never_crosses_a_rough_wall() {
    // 120 disks falling onto the rough bottom and settling into a pile
    // that rattles under the TC model: 0.1 s, about 1 s of CPU time.
    dense_lined_pipe_run(8, 15, 0.1, 50);
}

#[test]
fn dense_dissipative_pile_never_crosses_a_rough_wall_with_either_search() {
    // As above, shorter (0.05 s), with each search named.
    for nb in [Neighbours::CellList, Neighbours::List { shell: 0.05 }] {
        dense_lined_pipe_run_with(8, 15, 0.05, 25, nb);
    }
}

#[test]
#[ignore = "long: 400 disks for 0.5 s, about 3.5 minutes of CPU time"]
fn dense_dissipative_pile_never_crosses_a_rough_wall_long() {
    dense_lined_pipe_run(16, 25, 0.5, 500);
}

#[test]
fn removing_a_wall_removes_its_wall_disks() {
    // A disk dropped onto a rough floor: with the floor removed first it
    // falls straight through to the outflow, touching nothing.
    let mut s = single(
        0.2,
        0.5,
        Vec2::new(0.1, 2.0),
        Vec2::ZERO,
        0.0,
        Material::default(),
        Vec2::new(0.0, -9.81),
    );
    s.outflow_y = Some(-5.0);
    let mut e = Engine::new(&s, EdParams::default()).unwrap();
    e.remove_wall(0).unwrap();
    let mut rec = Recorder::default();
    while e.step(&mut rec).unwrap().is_some() {}
    assert!(rec.collisions.is_empty(), "{:?}", rec.collisions);
    assert_eq!(rec.exits.len(), 1);
    // And with the floor in place, it does hit the wall disk.
    let mut e = Engine::new(&s, EdParams::default()).unwrap();
    e.run_until(1.0, &mut ()).unwrap();
    assert!(e.stats().wall_disk_collisions > 0);
}
