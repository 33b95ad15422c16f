//! One disk alone: free flight on the parabola of docs/model.md section 2 must
//! be exact to round-off, and elastic smooth bounces (eps_w = 1,
//! beta0_w = -1) must happen at the closed-form times.

use ed::{EdParams, Engine, EventKind, Recorder};
use scene::{Disk, Material, Periodic, Rect, Scene, Vec2, Wall};

const G: f64 = 9.81;

/// Neighbour lists with shells of 0.1 diameter (the two flights below are
/// repeated with the cell list in `flights_are_exact_with_the_cell_list`).
fn lists() -> EdParams {
    EdParams {
        neighbours: ed::Neighbours::List { shell: 0.1 },
        ..EdParams::default()
    }
}

fn lone(pos: Vec2, vel: Vec2, radius: f64) -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(1.0, 1.0)));
    s.add_disk(Disk::new(pos, radius, 0.1).with_vel(vel));
    s
}

#[test]
fn parabola_after_one_second_is_exact() {
    let (r0, v0) = (Vec2::new(0.3, 0.5), Vec2::new(0.7, 2.0));
    let s = lone(r0, v0, 0.05);
    let mut e = Engine::new(&s, lists()).unwrap();
    e.run_until(1.0, &mut ()).unwrap();
    let snap = e.snapshot();
    let expect_r = r0 + v0 + 0.5 * s.gravity;
    let expect_v = v0 + s.gravity;
    // The disk flew through many shells of 0.1 diameter = 0.01 m (up past
    // 0.7 m, down below 0), which must not disturb its state.
    assert!(e.stats().shell_exits >= 100, "{:?}", e.stats());
    assert_eq!(e.stats().collisions(), 0);
    // Round-off: a few ulps of numbers of size ~5 (2e-15 per operation).
    assert!(
        (snap.pos[0] - expect_r).length() < 1e-14,
        "{:?} vs {expect_r:?}",
        snap.pos[0]
    );
    assert!((snap.vel[0] - expect_v).length() < 1e-14);
    assert_eq!(e.time(), 1.0);
}

#[test]
fn periodic_flight_wraps_exactly() {
    let (r0, v0) = (Vec2::new(0.3, 0.5), Vec2::new(7.3, -3.1));
    let mut s = lone(r0, v0, 0.05);
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    let mut e = Engine::new(&s, lists()).unwrap();
    e.run_until(1.0, &mut ()).unwrap();
    let p = e.snapshot().pos[0];
    let expect = Vec2::new(
        (0.3f64 + 7.3).rem_euclid(1.0),
        (0.5f64 - 3.1).rem_euclid(1.0),
    );
    // Each of the ~10 wraps subtracts the period exactly; round-off stays
    // at a few ulps of the unwrapped coordinate (~8).
    assert!((p - expect).length() < 1e-14, "{p:?} vs {expect:?}");
    // Square shells of half-width 0.01 m (0.1 diameter): the x coordinate,
    // the faster, leaves first every 0.01 / 7.3 s: 730 exits in 1 s.
    assert!(e.stats().shell_exits >= 700, "{:?}", e.stats());
}

/// The same two flights with the cell list: exact through its crossings.
#[test]
fn flights_are_exact_with_the_cell_list() {
    let params = EdParams {
        neighbours: ed::Neighbours::CellList,
        ..EdParams::default()
    };
    let (r0, v0) = (Vec2::new(0.3, 0.5), Vec2::new(0.7, 2.0));
    let s = lone(r0, v0, 0.05);
    let mut e = Engine::new(&s, params).unwrap();
    e.run_until(1.0, &mut ()).unwrap();
    let expect_r = r0 + v0 + 0.5 * s.gravity;
    // Cells of one diameter (0.1 m): ten or more crossings on the way.
    assert!(e.stats().cell_crossings >= 10, "{:?}", e.stats());
    // Round-off: a few ulps of numbers of size ~5, as above.
    assert!((e.snapshot().pos[0] - expect_r).length() < 1e-14);

    let (r0, v0) = (Vec2::new(0.3, 0.5), Vec2::new(7.3, -3.1));
    let mut s = lone(r0, v0, 0.05);
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    let mut e = Engine::new(&s, params).unwrap();
    e.run_until(1.0, &mut ()).unwrap();
    let expect = Vec2::new(
        (0.3f64 + 7.3).rem_euclid(1.0),
        (0.5f64 - 3.1).rem_euclid(1.0),
    );
    // As above: a few ulps of the unwrapped coordinate.
    assert!((e.snapshot().pos[0] - expect).length() < 1e-14);
    // Ten cells per period: about 100 crossings.
    assert!(e.stats().cell_crossings >= 100);
}

#[test]
fn bounces_between_side_walls_at_analytic_times() {
    let (a, x0, v) = (0.1, 0.5, 0.3);
    let mut s = lone(Vec2::new(x0, 0.5), Vec2::new(v, 0.0), a);
    s.gravity = Vec2::ZERO;
    s.add_wall(Wall::vertical("left", 0.0, true, Material::ELASTIC_SMOOTH));
    s.add_wall(Wall::vertical(
        "right",
        1.0,
        false,
        Material::ELASTIC_SMOOTH,
    ));
    let mut e = Engine::new(&s, EdParams::default()).unwrap();
    let mut rec = Recorder::default();
    e.run_until(10.0, &mut rec).unwrap();
    let t1 = (1.0 - a - x0) / v;
    let period = (1.0 - 2.0 * a) / v;
    let n = rec.collisions.len();
    // 10 s / (0.8 / 0.3 s) = 3.75 crossings of the box after the first hit.
    assert_eq!(n, 4);
    for (k, c) in rec.collisions.iter().enumerate() {
        let expect = t1 + k as f64 * period;
        // Round-off of the bounce chain: ~1e-16 per bounce, relative.
        assert!(
            (c.time - expect).abs() < 1e-14 * expect,
            "bounce {k} at {} vs {expect}",
            c.time
        );
        let wall = if k % 2 == 0 { 1 } else { 0 };
        assert_eq!(c.partner, scene::Partner::Wall(wall));
        assert_eq!(c.energy_lost, 0.0);
    }
    let snap = e.snapshot();
    // After 4 bounces it moves right again; unfold the motion.
    let since = 10.0 - (t1 + 3.0 * period);
    let expect_x = a + v * since;
    assert!(
        (snap.pos[0].x - expect_x).abs() < 1e-14,
        "{} vs {expect_x}",
        snap.pos[0].x
    );
    assert!((snap.vel[0].x - v).abs() < 1e-15 && snap.vel[0].y == 0.0);
}

#[test]
fn bounces_on_a_floor_at_analytic_times() {
    let (a, h) = (0.05, 0.25);
    let mut s = lone(Vec2::new(0.5, h), Vec2::ZERO, a);
    s.add_wall(Wall::floor("floor", 0.0, Material::ELASTIC_SMOOTH));
    let mut e = Engine::new(&s, EdParams::default()).unwrap();
    let mut rec = Recorder::default();
    let t_end = 3.0;
    e.run_until(t_end, &mut rec).unwrap();
    let t1 = (2.0 * (h - a) / G).sqrt();
    let period = 2.0 * t1;
    // Bounces at t1, 3 t1, 5 t1, ... below 3 s: t1 = 0.2019 s gives 7.
    assert_eq!(rec.collisions.len(), 7);
    for (k, c) in rec.collisions.iter().enumerate() {
        let expect = t1 * (2 * k + 1) as f64;
        // Each bounce reverses v exactly and the flight time is a stable
        // quadratic root; the chain keeps ~1e-15 relative per bounce.
        assert!(
            (c.time - expect).abs() < 1e-13 * expect,
            "bounce {k} at {} vs {expect}",
            c.time
        );
        assert_eq!(c.normal, Vec2::Y);
    }
    // The state at 3 s from the closed form: u = t mod period from the top.
    let u = t_end.rem_euclid(period);
    let w = u.min(period - u);
    let expect_y = h - 0.5 * G * w * w;
    let expect_vy = if u < t1 { -G * u } else { G * (period - u) };
    let snap = e.snapshot();
    // Round-off of ~15 parabola evaluations on numbers of size ~2.
    assert!(
        (snap.pos[0].y - expect_y).abs() < 1e-13,
        "{} vs {expect_y}",
        snap.pos[0].y
    );
    assert!(
        (snap.vel[0].y - expect_vy).abs() < 1e-13,
        "{} vs {expect_vy}",
        snap.vel[0].y
    );
    assert_eq!(snap.pos[0].x, 0.5);
}

#[test]
fn bounce_on_an_inclined_wall() {
    // A wall along y = x, domain above it (normal (-1, 1)/sqrt 2); a disk
    // dropped from rest at (0.5, 1.0) falls straight onto it.
    let a = 0.05;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(2.0, 2.0)));
    s.add_disk(Disk::new(Vec2::new(0.5, 1.0), a, 0.1));
    let n = Vec2::new(-1.0, 1.0) / 2f64.sqrt();
    s.add_wall(Wall::new(
        "slope",
        Vec2::ZERO,
        n,
        Material::ELASTIC_SMOOTH,
        scene::WallRole::Other,
    ));
    let mut e = Engine::new(&s, EdParams::default()).unwrap();
    let ev = loop {
        let ev = e.step(&mut ()).unwrap().unwrap();
        if matches!(ev.kind, EventKind::Wall { .. }) {
            break ev;
        }
    };
    // Gap n.r - a closes under the normal component of gravity n.g.
    let gap0 = n.dot(Vec2::new(0.5, 1.0)) - a;
    let expect = (2.0 * gap0 / (-n.dot(s.gravity))).sqrt();
    // A stable root of a quadratic on numbers of size 1: ~1e-16 relative.
    assert!((ev.time - expect).abs() < 1e-14, "{} vs {expect}", ev.time);
    // Elastic smooth: the normal component reverses, the tangential stays.
    let v_in = s.gravity * expect;
    let v_out = v_in - 2.0 * v_in.dot(n) * n;
    let v = e.snapshot().vel[0];
    assert!((v - v_out).length() < 1e-14, "{v:?} vs {v_out:?}");
}
