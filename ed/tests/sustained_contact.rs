//! Sustained contact with an immobile partner under gravity (docs/ed.md
//! "Sustained contact with immobile partners"): a disk touching a wall disk
//! or a flat floor with `v . n = 0` while gravity presses it in.
//!
//! Walton's rule gives no impulse at `v_n = 0` and the predictor finds the
//! disk touching on a closing piece, so without help the engine collides
//! again at the same instant forever. With the TC model on, every collision
//! with an immobile partner leaves the disk with a normal speed of at least
//! `v_min = |g_n| t_c` (`g_n = g . n < 0`): it comes back `2 t_c` later and
//! the contact becomes a train of bounces. Checked here:
//!
//! - on top of a wall disk, on its side (the configuration of the rough-wall
//!   run that stalled: normal (0.8613, 0.5082), velocity (0.0086, -0.0146)
//!   m/s) and on a flat floor: 1 ms of simulated time in a bounded number
//!   of events, no overlap beyond `1e-9` of contact at any event, every
//!   record's energy gain at most `m v_min^2 / 2` (one lift), the energy
//!   gain of the run below the records' gains, and the records accounting
//!   for the energy change;
//! - on the floor the bounces carry friction: a disk sliding without spin
//!   ends up rolling at `2/3` of its speed, as a disk under a steady normal
//!   force does (angular momentum about the contact point is conserved);
//! - with `t_c = 0` the collapse guard still stops the same set-ups with its
//!   message.

use ed::{EdError, EdParams, Engine, Observer};
use scene::{CollisionRecord, Disk, Material, Partner, Rect, Scene, Vec2, Wall, WallDisk};

/// Contact duration of the TC model, s: the value of the pipe runs.
const T_C: f64 = 1e-8;
/// Simulated time each run must reach, s.
const T_END: f64 = 1e-3;
/// Gravity, m/s^2.
const G: Vec2 = Vec2::new(0.0, -9.81);
/// Radii of the moving disk and of the wall disk, m (the stalled run's
/// disk 1125 and a wall disk of the default rough wall).
const A: f64 = 0.406e-3;
const B: f64 = 0.5e-3;
/// Height of a disk resting on the floor, m: off the grid's cell
/// boundaries (y = 0 is one), so the run is bounces, not crossings.
const Y: f64 = 0.3e-3;

/// Sums what the collision records say.
#[derive(Default)]
struct Tally {
    collisions: u64,
    /// Records with a net gain (`energy_lost < 0`): the lift added more
    /// than the rule dissipated.
    gains: u64,
    /// Largest energy one record gained (`-energy_lost`), J.
    max_gain: f64,
    /// Sum of `energy_lost` over all records, J (negative parts included).
    lost: f64,
    /// Sum of the gains alone, J.
    gained: f64,
}

impl Observer for Tally {
    fn on_collision(&mut self, c: &CollisionRecord) {
        self.collisions += 1;
        self.lost += c.energy_lost;
        if c.energy_lost < 0.0 {
            self.gains += 1;
            self.gained -= c.energy_lost;
            self.max_gain = self.max_gain.max(-c.energy_lost);
        }
    }
}

/// A scene with one glass disk at `pos` with `vel`, a floor at `floor_at`
/// (rough wall material; the wall disk lines it) and, if `wall_disk`, one
/// wall disk at the origin.
fn scene(pos: Vec2, vel: Vec2, wall_disk: bool, floor_at: f64) -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::splat(-5e-3), Vec2::splat(5e-3)));
    s.gravity = G;
    s.add_wall(Wall::floor("floor", floor_at, Material::FIG1_WALL));
    if wall_disk {
        s.add_wall_disk(WallDisk::new(Vec2::ZERO, B, 0));
    }
    s.add_disk(Disk::with_density(pos, A, scene::GLASS_DENSITY).with_vel(vel));
    s
}

/// Potential plus kinetic energy of the one disk, J.
fn energy(e: &Engine) -> f64 {
    let s = e.snapshot();
    let (m, v, w) = (s.mass[0], s.vel[0], s.spin[0]);
    0.5 * m * v.length_squared() + 0.25 * m * A * A * w * w - m * G.dot(s.pos[0])
}

/// Runs to `T_END` event by event, checking the gap to the partner at every
/// event (`gap(pos)`, relative to the contact distance `contact`). Returns
/// the engine and the tally.
fn run_checked(s: &Scene, gap: impl Fn(Vec2) -> f64, contact: f64) -> (Engine, Tally, f64) {
    let params = EdParams {
        t_c: T_C,
        ..EdParams::default()
    };
    let mut e = Engine::new(s, params).unwrap();
    let e0 = energy(&e);
    let mut tally = Tally::default();
    let mut worst = 0.0f64;
    while let Some(ev) = e.step(&mut tally).unwrap() {
        let p = e.snapshot().pos[0];
        worst = worst.min(gap(p) / contact);
        if ev.time >= T_END {
            break;
        }
    }
    assert!(
        e.time() >= T_END,
        "stopped at t = {} s before {T_END} s",
        e.time()
    );
    // The engine never overlaps a partner beyond 1e-9 of contact: the
    // predictor places contacts to round-off (about 1e-16 relative).
    assert!(worst > -1e-9, "overlap {worst:e} of contact");
    (e, tally, e0)
}

/// The checks every sustained-contact run shares. `g_n` is the gravity
/// component into the partner at the start (largest it gets in the run).
fn check_budget(e: &Engine, tally: &Tally, e0: f64, g_n: f64) {
    let stats = e.stats();
    let m = e.snapshot().mass[0];
    eprintln!(
        "{:?}; net gains {}, gained {:e} J, lost {:e} J",
        stats, tally.gains, tally.gained, tally.lost
    );
    // Bounded work: each bounce flies 2 v_min / |g_n| = 2 t_c (longer on a
    // convex wall disk, where the surface falls away), so 1 ms takes about
    // T / (2 t_c) = 5e4 collisions; allowing T / t_c leaves room for
    // flights that round-off shortens and for a few cell crossings, and a
    // zero-time storm would exceed it at once.
    let cap = (T_END / T_C) as u64;
    assert!(
        stats.events + stats.stale_events <= cap,
        "{} events",
        stats.events
    );
    // And the contact is really a train of bounces (not a fly-off): at
    // least half the expected number of collisions, T / (4 t_c).
    assert!(
        tally.collisions >= cap / 4,
        "{} collisions",
        tally.collisions
    );
    // No record gains more than one lift can add, m v_min^2 / 2 (v_min = |g_n| t_c; 1e-12 for
    // the round-off of the closed form).
    let v_min = g_n.abs() * T_C;
    let bound = 0.5 * m * v_min * v_min;
    assert!(
        tally.max_gain <= bound * (1.0 + 1e-12),
        "a record gained {:e} J > m v_min^2 / 2 = {bound:e} J",
        tally.max_gain
    );
    // The energy gain of the whole run stays below the records' gains (the
    // rule only dissipates), themselves below N m v_min^2 / 2. Slack: the position
    // round-off of the potential energy, m |g| ulp(1e-3 m) per event
    // (2e-19 m), doubled for the smaller one of the kinetic energy
    // (m |v| ulp(|v|) ~ m 1e-19 for |v| ~ 0.02 m/s); each is far below one
    // lift's m v_min^2 / 2 ~ m 5e-15 m^2/s^2.
    let slack = 2.0 * m * 9.81 * 2.2e-19 * (stats.events as f64);
    let gain = energy(e) - e0;
    assert!(
        gain <= tally.gained + slack,
        "gain {gain:e} J > the records' gains {:e} J",
        tally.gained
    );
    assert!(tally.gained <= tally.gains as f64 * bound * (1.0 + 1e-12));
    // The records account for the energy: E0 - E = sum of energy_lost, to
    // the same slack plus the records' own round-off (1e-12 of the
    // dissipated total).
    assert!(
        ((e0 - energy(e)) - tally.lost).abs() <= slack + 1e-12 * tally.lost.abs() + 1e-12 * e0,
        "balance: E0 - E = {:e} J, records {:e} J",
        e0 - energy(e),
        tally.lost
    );
}

#[test]
fn resting_on_top_of_a_wall_disk_bounces_on() {
    let s = scene(Vec2::new(0.0, A + B), Vec2::ZERO, true, -4e-3);
    let (e, tally, e0) = run_checked(&s, |p| p.length() - (A + B), A + B);
    check_budget(&e, &tally, e0, G.y);
    // It stays on top: the normal is exactly (0, 1), so nothing tips it.
    let p = e.snapshot().pos[0];
    assert!(p.x.abs() < 1e-15 && (p.y - (A + B)).abs() < 1e-12, "{p}");
}

/// The stalled run's configuration: disk 1125 against a wall disk with
/// normal (0.8613, 0.5082) and velocity (0.0085977, -0.0145715) m/s,
/// `v . n = 0` to round-off, gravity pressing it in with g_n = -4.98 m/s^2
/// (v_t^2 / s = 0.3 m/s^2 is too small for it to fly off).
#[test]
fn sliding_down_the_side_of_a_wall_disk_bounces_on() {
    let n = Vec2::new(0.8613, 0.5082).normalize();
    let t = Vec2::new(-n.y, n.x);
    let v = -0.0169 * t;
    let s = scene((A + B) * n, v, true, -4e-3);
    let (e, tally, e0) = run_checked(&s, |p| p.length() - (A + B), A + B);
    check_budget(&e, &tally, e0, G.dot(n));
    // Still in contact at the end: the surface turned by about 20 mrad, the
    // bounces rise by v_min^2 / (2 |g_n|) ~ 1e-15 m.
    let p = e.snapshot().pos[0];
    assert!((p.length() - (A + B)).abs() < 1e-12, "{p}");
}

#[test]
fn sliding_on_a_floor_bounces_on_and_ends_up_rolling() {
    let v0 = 0.01;
    let s = scene(Vec2::new(0.0, Y), Vec2::new(v0, 0.0), false, Y - A);
    let (e, tally, e0) = run_checked(&s, |p| p.y - Y, A);
    check_budget(&e, &tally, e0, G.y);
    // Friction: the lifted bounces are dissipative (2 t_c apart), so
    // Coulomb's law acts with the average normal force m g; sliding stops
    // after v0 / (3 mu g (1 + eps) / 2) = 0.68 ms (mu = 0.5, eps = 0.99),
    // then sticking bounces damp the contact-point speed by beta0 = 0.5
    // each. Angular momentum about the contact point is conserved, so the
    // disk rolls at 2 v0 / 3 with a w = -v. Bounds 1e-6 v0: what is left of
    // sliding after 0.3 ms of sticking bounces is far smaller.
    let snap = e.snapshot();
    let (v, w) = (snap.vel[0], snap.spin[0]);
    assert!((v.x - 2.0 * v0 / 3.0).abs() < 1e-6 * v0, "v = {v}");
    assert!((v.x + A * w).abs() < 1e-6 * v0, "v = {v}, a w = {}", A * w);
}

/// With the TC model off, the lift is off and the collapse guard stops the
/// zero-time loop with its message.
#[test]
fn without_tc_the_guard_still_stops_it() {
    let cases = [
        scene(Vec2::new(0.0, A + B), Vec2::ZERO, true, -4e-3),
        scene(Vec2::new(0.0, Y), Vec2::new(0.01, 0.0), false, Y - A),
    ];
    for s in &cases {
        let mut e = Engine::new(s, EdParams::default()).unwrap();
        let mut tally = Tally::default();
        let err = e.run_until(T_END, &mut tally).unwrap_err();
        assert!(matches!(err, EdError::InelasticCollapse { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(
            msg.contains("inelastic collapse") && msg.contains("t_c"),
            "{msg}"
        );
        // Nothing was lifted: no record gains energy.
        assert_eq!(tally.gains, 0);
        assert!(e.time() < T_END);
    }
}

/// The lift only acts against gravity: a disk touching a vertical wall
/// (g_n = 0) with v . n = 0 gets nothing, and a record says so.
#[test]
fn no_lift_without_gravity_into_the_partner() {
    let mut s = Scene::new(Rect::new(Vec2::splat(-5e-3), Vec2::splat(5e-3)));
    s.gravity = G;
    s.add_wall(Wall::vertical("left", -A, true, Material::FIG1_WALL));
    s.add_disk(
        Disk::with_density(Vec2::new(0.0, 0.0), A, scene::GLASS_DENSITY)
            .with_vel(Vec2::new(-0.01, 0.0)),
    );
    let params = EdParams {
        t_c: T_C,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    let mut rec = ed::Recorder::default();
    e.run_until(1e-3, &mut rec).unwrap();
    let c = &rec.collisions;
    assert!(!c.is_empty());
    assert!(c
        .iter()
        .all(|r| r.partner == Partner::Wall(0) && r.energy_lost >= 0.0));
}
