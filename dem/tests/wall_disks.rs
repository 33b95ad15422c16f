//! Rough walls: wall disks are immobile partners of infinite mass and
//! inertia with their wall's material (docs/model.md section 3; DEM mapping of
//! section 6 with `m_ij = m_i`, as for flat walls), reported as their wall.
//!
//! Binary impacts against a wall disk (normal restitution, Walton's sliding
//! law), an elastic smooth disk bouncing in a box lined with wall disks
//! (energy kept to the integrator's order), a frictional pile in a pipe
//! lined with wall disks (no disk passes through a row; the wall disks do
//! not move), a checkpoint with wall disks, the removal of a lined wall, and
//! the rapier-native mode with wall disks as fixed bodies.

use dem::impact::walton_beta;
use dem::{ContactSummary, DemMode, DemParams, Engine, Observer};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{
    Disk, Material, Partner, Rect, Scene, Vec2, Wall, WallDisk, WallRole, GLASS_DENSITY, Q_DISK,
};

const A: f64 = 0.5e-3;

#[derive(Default)]
struct Catch(Vec<ContactSummary>);

impl Observer for Catch {
    fn on_contact(&mut self, s: &ContactSummary) {
        self.0.push(*s);
    }
}

/// A disk of radius 0.5 mm hitting a wall disk of radius `rw` (centre at
/// the origin, lining a flat wall far below) along `n = (0, 1)` with normal
/// contact speed `v_n` and tangential `v_t` (along `t = (-1, 0)`), no
/// gravity; the contact begins `gap_steps` steps in. Returns the realised
/// `(eps, beta)` in the frame of the first normal and the contact's summary.
fn impact(
    m: Material,
    rw: f64,
    v_n: f64,
    v_t: f64,
    gap_steps: f64,
    params: DemParams,
) -> (f64, f64, ContactSummary) {
    let mut s = Scene::new(Rect::new(Vec2::new(-0.01, -0.01), Vec2::new(0.01, 0.01)));
    s.gravity = Vec2::ZERO;
    s.material = Material::new(0.5, 0.1, 0.1);
    let lining = s.add_wall(Wall::new(
        "lining",
        Vec2::new(0.0, -0.009),
        Vec2::Y,
        m,
        WallRole::Other,
    ));
    s.add_wall_disk(WallDisk::new(Vec2::ZERO, rw, lining));
    let gap = gap_steps * v_n * params.dt();
    s.add_disk(
        Disk::with_density(Vec2::new(0.0, A + rw + gap), A, GLASS_DENSITY)
            .with_vel(Vec2::new(-v_t, -v_n)),
    );
    let mut e = Engine::new(&s, params).expect("valid scene");
    let vc = |e: &Engine| {
        let sn = e.snapshot();
        let t = Vec2::new(-1.0, 0.0);
        let v = sn.vel[0] - sn.radius[0] * sn.spin[0] * t;
        (v.y, v.dot(t))
    };
    let (n0, t0) = vc(&e);
    let mut c = Catch::default();
    while c.0.is_empty() {
        e.step(&mut c).expect("finite");
        assert!(e.stats().steps < 100_000, "the contact ends");
    }
    let (n1, t1) = vc(&e);
    (-n1 / n0, -t1 / t0, c.0[0])
}

/// Normal impact on a wall disk: the head-on contact with a partner of
/// infinite mass is the same one-dimensional oscillator as with a flat wall
/// (`m_ij = m_i`, the normal does not turn), so it has the flat wall's
/// bound: the 0.2 % at `t_c / dt = 50` (tests/normal_impact.rs;
/// worst there 2.0e-4 at eps 0.9, 6.6e-4 at `t_c/dt = 50.5`). Measured here,
/// worst over eight onset phases, the same for wall-disk radii 0.5 and
/// 0.2 mm: 2.0e-4 / 6.6e-4 (eps 0.9, `t_c/dt` 50 / 50.5), 4.8e-5 / 5.0e-4
/// (0.98), 1.6e-5 / 4.8e-4 (1), the flat wall's figures.
/// The record names the wall, with the normal from the wall disk.
#[test]
fn normal_impact_on_a_wall_disk_gives_eps() {
    for eps in [0.9, 0.98, 1.0] {
        let m = Material::new(eps, 0.5, 0.5);
        for rw in [0.5e-3, 0.2e-3] {
            for frac in [50.0, 50.5] {
                let params = DemParams {
                    dt_fraction: frac,
                    ..Default::default()
                };
                let mut worst = 0.0f64;
                for k in 0..8 {
                    let (e, _, c) = impact(m, rw, 0.1, 0.0, 3.0 + k as f64 / 8.0, params);
                    assert_eq!(c.partner, Partner::Wall(0));
                    assert!((c.normal_start - Vec2::Y).length() < 1e-12);
                    worst = worst.max((e / eps - 1.0).abs());
                }
                assert!(
                    worst < 2e-3,
                    "eps {eps} rw {rw} frac {frac}: relative error {worst:.3e}"
                );
            }
        }
    }
}

/// Oblique impact in sliding against Walton's `-1 + mu (1 + eps) 3 /
/// tan psi` (docs/model.md section 3 with `m_ij = m_i`). As between two disks,
/// the normal turns while the disk slides over the wall disk's rim, by about
/// `v_t t_c / (a + a_w)`; at `v_n = 0.01 m/s` that is below 1e-3 rad and
/// the disk-pair bound 5e-3 of tests/oblique_impact.rs applies. Measured:
/// 0.14063 vs 0.14000 (tan psi 2.5), -0.28751 vs -0.28750 (4), -0.71640 vs
/// -0.71500 (10); eps in the first normal's frame 0.8994, 0.8985, 0.8899.
#[test]
fn sliding_impact_on_a_wall_disk_follows_walton() {
    let m = Material::new(0.9, 0.5, 0.5);
    for tan_psi in [2.5, 4.0, 10.0] {
        let v_n = 0.01;
        let (e, b, _) = impact(m, A, v_n, v_n * tan_psi, 3.25, DemParams::default());
        let w = walton_beta(&m, tan_psi);
        assert!(
            (b - w).abs() < 5e-3,
            "tan psi {tan_psi}: beta {b}, Walton {w}"
        );
        // The normal restitution in the first normal's frame moves by the
        // turn too (1.1e-2 at tan psi 10): bound 0.02.
        assert!((e - 0.9).abs() < 0.02, "tan psi {tan_psi}: eps {e}");
    }
}

/// A square box of side `side` (m): four flat walls, each lined with wall
/// disks of radius `rw` whose centres sit on the wall line every `pitch`.
fn lined_box(side: f64, rw: f64, pitch: f64, m: Material) -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(side, side)));
    s.material = m;
    let walls = [
        s.add_wall(Wall::vertical("left", 0.0, true, m)),
        s.add_wall(Wall::vertical("right", side, false, m)),
        s.add_wall(Wall::floor("bottom", 0.0, m)),
        s.add_wall(Wall::new(
            "top",
            Vec2::new(0.0, side),
            Vec2::NEG_Y,
            m,
            WallRole::Other,
        )),
    ];
    let count = (side / pitch).round() as usize;
    for k in 0..=count {
        let u = k as f64 * side / count as f64;
        s.add_wall_disk(WallDisk::new(Vec2::new(0.0, u), rw, walls[0]));
        s.add_wall_disk(WallDisk::new(Vec2::new(side, u), rw, walls[1]));
        s.add_wall_disk(WallDisk::new(Vec2::new(u, 0.0), rw, walls[2]));
        s.add_wall_disk(WallDisk::new(Vec2::new(u, side), rw, walls[3]));
    }
    s
}

/// eps = 1, no friction: a disk bouncing among wall disks (a box lined with
/// bumps of radius 0.3 mm every 0.9 mm, so it meets them at every angle and
/// sometimes two at once) keeps its kinetic energy to the integrator's
/// order. Each contact's onset and end are kinks of the spring force, each
/// worth at most `(pi dt / t_c)^2 / 4` of the energy (tests/integrator.rs,
/// `elastic_bounces_conserve_energy_to_second_order`). The kinetic energy
/// is compared whenever no contact is live (while one is, part of the
/// energy sits in its spring): between two such moments it changes by at
/// most `n (pi dt / t_c)^2 / 2` for the `n` contacts that ended in between,
/// and over the whole run by at most the sum. Spin is untouched (no
/// friction). No gravity. Measured: worst 5.7e-4 per contact at
/// `t_c/dt = 50` (envelope 2.0e-3), 1.9e-4 at 100 (4.9e-4); after 60
/// contacts -1.9e-3 and -2.0e-4.
#[test]
fn elastic_disk_among_wall_disks_keeps_its_energy() {
    for frac in [50.0, 100.0] {
        let m = Material::ELASTIC_SMOOTH;
        let mut s = lined_box(8e-3, 0.3e-3, 0.9e-3, m);
        s.gravity = Vec2::ZERO;
        let v = Vec2::new(1.0, 0.37_f64.sqrt()).normalize() * 1.0;
        s.add_disk(
            Disk::with_density(Vec2::new(4e-3, 4.1e-3), A, GLASS_DENSITY)
                .with_vel(v)
                .with_spin(30.0),
        );
        s.validate().expect("valid");
        let params = DemParams {
            t_c: 1e-4,
            dt_fraction: frac,
            ..Default::default()
        };
        let mut e = Engine::new(&s, params).expect("valid");
        let ke = |e: &Engine| {
            let sn = e.snapshot();
            0.5 * sn.mass[0] * sn.vel[0].length_squared()
                + 0.5 * Q_DISK * sn.mass[0] * sn.radius[0].powi(2) * sn.spin[0].powi(2)
        };
        let e0 = ke(&e);
        let per_kink_pair = (std::f64::consts::PI / frac).powi(2) / 2.0;
        let (mut last, mut contacts, mut worst) = (e0, 0usize, 0.0f64);
        let mut c = Catch::default();
        let mut multiple = 0;
        while contacts < 60 {
            e.step(&mut c).expect("finite");
            let live = e.contacts().count();
            if live > 1 {
                multiple += 1;
            }
            if c.0.len() > contacts && live == 0 {
                let ended = c.0.len() - contacts;
                contacts = c.0.len();
                let now = ke(&e);
                let err = ((now - last) / e0).abs();
                worst = worst.max(err / ended as f64);
                assert!(
                    err < ended as f64 * per_kink_pair,
                    "t_c/dt {frac}, contact {contacts}: energy error {err:.3e} over {ended} contacts"
                );
                last = now;
            }
        }
        assert!(multiple > 0, "some bounces touch two wall disks at once");
        assert!(c.0.iter().all(|c| matches!(c.partner, Partner::Wall(_))));
        assert!((ke(&e) / e0 - 1.0).abs() < contacts as f64 * per_kink_pair);
        assert_eq!(e.snapshot().spin[0], 30.0, "smooth contacts leave the spin");
        eprintln!(
            "t_c/dt {frac}: worst per-contact energy error {worst:.2e}, after {contacts}: {:.2e}",
            ke(&e) / e0 - 1.0
        );
    }
}

/// A pipe of width `width` with flat side walls lined by wall disks of
/// radius `rw` every `pitch` (centres on the wall lines) from the floor up
/// to `height`, a floor, and `n` disks (radii 0.45-0.5 mm) stacked in it
/// with small random velocities. Fig. 1 materials. Outflow 5 mm below the
/// floor.
fn lined_pipe(n: usize, cols: usize, rw: f64, pitch: f64, seed: u64) -> Scene {
    let d0 = 1.0e-3;
    let width = cols as f64 * 1.02 * d0 + 0.6e-3 + 2.0 * rw;
    let rows = n.div_ceil(cols);
    let height = (rows as f64 + 2.0) * d0;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, height)));
    s.material = Material::new(0.98, 0.5, 0.5);
    let left = s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    let right = s.add_wall(Wall::vertical("right", width, false, Material::FIG1_WALL));
    s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    s.outflow_y = Some(-5e-3);
    let mut y = -10e-3;
    while y <= height {
        s.add_wall_disk(WallDisk::new(Vec2::new(0.0, y), rw, left));
        s.add_wall_disk(WallDisk::new(Vec2::new(width, y), rw, right));
        y += pitch;
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let pitch_x = 1.02 * d0;
    for k in 0..n {
        let (row, col) = (k / cols, k % cols);
        let shift = if row % 2 == 0 { 0.0 } else { 0.5 * pitch_x };
        let a = 0.45e-3 + 0.05e-3 * rng.random::<f64>();
        let pos = Vec2::new(
            rw + 0.51e-3 + shift + col as f64 * pitch_x,
            0.51e-3 + row as f64 * pitch_x * 3f64.sqrt() / 2.0,
        );
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        s.add_disk(
            Disk::with_density(pos, a, GLASS_DENSITY)
                .with_vel(Vec2::new(angle.cos(), angle.sin()) * 0.03),
        );
    }
    s.validate().expect("the stack is a valid scene");
    s
}

/// Deepest penetration of any disk into any wall disk, relative to the
/// contact distance, and whether every disk still in the pipe has its
/// centre between the two rows.
fn inside(s: &Scene, e: &Engine) -> (f64, bool) {
    let sn = e.snapshot();
    let width = s.domain.size().x;
    let mut worst = 0.0f64;
    let mut ok = true;
    for k in 0..sn.len() {
        let p = sn.pos[k];
        if p.y > s.outflow_y.unwrap() {
            ok &= p.x > 0.0 && p.x < width;
        }
        for w in &s.wall_disks {
            let contact = sn.radius[k] + w.radius();
            worst = worst.max((contact - (p - w.pos).length()) / contact);
        }
    }
    (worst, ok)
}

/// Runs the lined pipe: settle on the floor, remove it, let the pile fall
/// along the rough walls; every `check` steps no disk has crossed a row and
/// no overlap with a wall disk exceeds the bound below; the wall disks'
/// centres are bit-unchanged at the end. Returns the deepest overlap seen,
/// relative to the contact distance.
///
/// Bound: an impact at speed `v` overlaps by `v t_c / pi`; no disk moves
/// much faster than the free fall from rest plus its initial 0.03 m/s,
/// `v_ff = 0.03 + g t_fall`, so the bound is `1.5 v_ff t_c / pi` over the
/// smallest contact distance (0.7 mm), the 1.5 for collisions that hand a
/// disk more than its own fall speed. (A disk at rest under the weight of
/// ten layers overlaps by only `10 m g t_c^2 / pi^2 ~ 1e-7 m`.)
fn pipe_run(n: usize, settle: usize, fall: usize, check: usize) -> f64 {
    // Wall disks of radius 0.25 mm every 0.6 mm: bumps a disk cannot slip
    // between (the gap, 0.1 mm, is far below the smallest disk).
    let s = lined_pipe(n, 10, 0.25e-3, 0.6e-3, 4);
    let params = DemParams {
        t_c: 1e-4,
        ..Default::default()
    };
    let mut e = Engine::new(&s, params).expect("valid");
    let v_ff = 0.03 + scene::G_STANDARD * fall as f64 * params.dt();
    let max_rel = 1.5 * v_ff * params.t_c / std::f64::consts::PI / 0.7e-3;
    let before: Vec<u64> = e
        .wall_disk_positions()
        .iter()
        .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
        .collect();
    let mut deepest = 0.0f64;
    let mut wall_contacts = 0usize;
    struct Count<'a>(&'a mut usize);
    impl Observer for Count<'_> {
        fn on_collision(&mut self, r: &scene::CollisionRecord) {
            if matches!(r.partner, Partner::Wall(0 | 1)) {
                *self.0 += 1;
            }
        }
    }
    for step in 0..settle + fall {
        if step == settle {
            e.remove_wall(2).expect("the floor exists");
        }
        e.step(&mut Count(&mut wall_contacts)).expect("finite");
        if step % check == 0 {
            let (rel, ok) = inside(&s, &e);
            assert!(ok, "step {step}: a disk crossed a wall-disk row");
            assert!(
                rel < max_rel,
                "step {step}: overlap {rel:.3e} of the contact distance"
            );
            deepest = deepest.max(rel);
        }
    }
    let after: Vec<u64> = e
        .wall_disk_positions()
        .iter()
        .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
        .collect();
    assert_eq!(before, after, "the wall disks moved");
    assert!(wall_contacts > 50, "the pile rubs on the rough walls");
    deepest
}

/// A short dense pile (120 disks) in a pipe lined with wall disks: it
/// settles for 20 ms on the floor, then falls for 20 ms along the rough
/// walls. Overlap bound (see `pipe_run`) 1.5 %; measured deepest 4.1e-3 of
/// the contact distance.
#[test]
fn pile_in_a_lined_pipe_stays_inside() {
    let deepest = pipe_run(120, 10_000, 10_000, 10);
    eprintln!("deepest wall-disk overlap {deepest:.3e} of the contact distance");
}

/// The long version: 400 disks, 0.2 s settling and 0.2 s of fall.
#[test]
#[ignore = "long: 200000 steps of 400 disks"]
fn long_pile_in_a_lined_pipe_stays_inside() {
    let deepest = pipe_run(400, 100_000, 100_000, 50);
    eprintln!("deepest wall-disk overlap {deepest:.3e} of the contact distance");
}

/// A checkpoint carries the wall disks and their contacts: resumed
/// mid-fall in the lined pipe, the run is bit-identical.
#[test]
fn resume_with_wall_disks_is_bit_identical() {
    let s = lined_pipe(60, 10, 0.25e-3, 0.6e-3, 8);
    let params = DemParams {
        t_c: 1e-4,
        ..Default::default()
    };
    let bits = |e: &Engine| {
        let sn = e.snapshot();
        let mut b = vec![sn.time.to_bits()];
        for k in 0..sn.len() {
            b.extend(
                [
                    sn.pos[k].x,
                    sn.pos[k].y,
                    sn.vel[k].x,
                    sn.vel[k].y,
                    sn.spin[k],
                ]
                .map(f64::to_bits),
            );
        }
        b
    };
    #[derive(Default)]
    struct Log(Vec<u64>);
    impl Observer for Log {
        fn on_contact(&mut self, c: &ContactSummary) {
            self.0.push(c.i as u64);
            self.0.push(match c.partner {
                Partner::Disk(j) => j as u64,
                Partner::Wall(w) => 1 << 40 | w as u64,
            });
            self.0.extend(
                [c.t_start, c.t_end, c.impulse.x, c.impulse.y, c.energy_lost].map(f64::to_bits),
            );
        }
    }
    let run = |resume: bool| {
        let mut e = Engine::new(&s, params).unwrap();
        for _ in 0..4000 {
            e.step(&mut ()).unwrap();
        }
        e.remove_wall(2).unwrap();
        for _ in 0..1000 {
            e.step(&mut ()).unwrap();
        }
        if resume {
            let bytes = e.checkpoint().unwrap().to_bytes();
            e = Engine::from_checkpoint(&dem::Checkpoint::from_bytes(&bytes).unwrap()).unwrap();
        }
        let mut log = Log::default();
        for _ in 0..3000 {
            e.step(&mut log).unwrap();
        }
        (bits(&e), log.0, e.wall_disk_positions())
    };
    let (a, la, wa) = run(false);
    let (b, lb, wb) = run(true);
    assert!(a == b, "the resumed state differs");
    assert!(la == lb, "the reports after the checkpoint differ");
    assert!(!la.is_empty());
    assert_eq!(wa, wb);
}

/// Removing a lined wall removes its wall disks: a disk resting on a floor
/// lined with wall disks falls once the floor goes, and its contacts with
/// the lining end (reported as the floor).
#[test]
fn removing_a_wall_removes_its_wall_disks() {
    let mut s = Scene::new(Rect::new(Vec2::new(-5e-3, -5e-3), Vec2::new(5e-3, 5e-3)));
    // Dissipative, so that the disk comes to rest within the run.
    let floor = s.add_wall(Wall::floor("bottom", 0.0, Material::new(0.3, 0.5, 0.5)));
    for k in -4..=4 {
        s.add_wall_disk(WallDisk::new(
            Vec2::new(k as f64 * 0.5e-3, 0.0),
            0.25e-3,
            floor,
        ));
    }
    s.add_disk(Disk::with_density(
        Vec2::new(0.1e-3, 0.8e-3),
        A,
        GLASS_DENSITY,
    ));
    let mut e = Engine::new(
        &s,
        DemParams {
            t_c: 1e-4,
            ..Default::default()
        },
    )
    .unwrap();
    let mut c = Catch::default();
    for _ in 0..20_000 {
        e.step(&mut c).unwrap();
    }
    let rest = e.snapshot().pos[0].y;
    // At rest on the bumps, above the flat floor (centre higher than A).
    assert!(rest > A, "resting height {rest}");
    assert!(e.contacts().count() >= 1);
    e.remove_wall(floor).unwrap();
    assert_eq!(e.contacts().count(), 0, "the lining went with the floor");
    let n_before = c.0.len();
    for _ in 0..2000 {
        e.step(&mut c).unwrap();
    }
    assert!(c.0.len() > n_before, "the lining's contacts were reported");
    assert!(c.0[n_before..]
        .iter()
        .all(|s| s.partner == Partner::Wall(floor)));
    assert!(e.snapshot().pos[0].y < rest, "the disk falls");
}

/// The rapier-native mode: wall disks are fixed rigid bodies; a head-on
/// impact rebounds with rapier's restitution (a velocity target, met
/// exactly in a one-step impact, as on a flat wall: docs/dem.md) and the
/// body does not move.
#[test]
fn native_mode_wall_disks_are_fixed_bodies() {
    let mut s = Scene::new(Rect::new(Vec2::new(-0.01, -0.01), Vec2::new(0.01, 0.01)));
    s.gravity = Vec2::ZERO;
    let m = Material::new(0.9, 0.5, 0.5);
    let lining = s.add_wall(Wall::new(
        "lining",
        Vec2::new(0.0, -0.009),
        Vec2::Y,
        m,
        WallRole::Other,
    ));
    s.add_wall_disk(WallDisk::new(Vec2::ZERO, A, lining));
    s.add_disk(
        Disk::with_density(Vec2::new(0.0, 2.0 * A + 1e-5), A, GLASS_DENSITY)
            .with_vel(Vec2::new(0.0, -0.1)),
    );
    let params = DemParams {
        mode: DemMode::RapierNative,
        ..Default::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    let mut c = Catch::default();
    while c.0.is_empty() {
        e.step(&mut c).unwrap();
        assert!(e.stats().steps < 100_000, "the contact ends");
    }
    let v = e.snapshot().vel[0];
    // rapier's restitution target, met to its solver's tolerance (the flat
    // wall's figure in docs/dem.md is 0.9000): 1e-3.
    assert!((v.y / 0.1 - 0.9).abs() < 1e-3, "rebound {v}");
    assert_eq!(c.0[0].partner, Partner::Wall(lining));
    assert_eq!(e.wall_disk_positions(), vec![Vec2::ZERO]);
}

/// A channel periodic in y, lined on both sides with wall disks, and a fast
/// gas in it: at every step the number of live contacts of each disk with
/// the linings equals the brute-force count of wall disks it overlaps
/// (minimum image), so contacts across the periodic boundary, found
/// through the disks' ghosts, are never missed.
#[test]
fn periodic_lined_channel_finds_every_wall_disk_contact() {
    let (width, height, rw, pitch) = (6e-3, 8e-3, 0.3e-3, 0.8e-3);
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, height)));
    s.periodic = scene::Periodic { x: false, y: true };
    s.gravity = Vec2::ZERO;
    s.material = Material::new(0.9, 0.5, 0.5);
    let m = Material::new(0.9, 0.5, 0.5);
    let left = s.add_wall(Wall::vertical("left", 0.0, true, m));
    let right = s.add_wall(Wall::vertical("right", width, false, m));
    for k in 0..(height / pitch).round() as usize {
        let y = k as f64 * pitch;
        s.add_wall_disk(WallDisk::new(Vec2::new(0.0, y), rw, left));
        s.add_wall_disk(WallDisk::new(Vec2::new(width, y), rw, right));
    }
    let mut rng = Pcg64::seed_from_u64(2);
    for row in 0..7 {
        for col in 0..4 {
            let pos = Vec2::new(1.05e-3 + col as f64 * 1.3e-3, (row as f64 + 0.5) * 1.14e-3);
            let angle = std::f64::consts::TAU * rng.random::<f64>();
            s.add_disk(
                Disk::with_density(pos, 0.4e-3, GLASS_DENSITY)
                    .with_vel(Vec2::new(angle.cos(), angle.sin()) * 1.0),
            );
        }
    }
    s.validate().expect("valid");
    let mut e = Engine::new(&s, DemParams::default()).expect("valid");
    let mut seen = 0usize;
    let mut across = 0usize;
    // 6 ms at 1 m/s: every disk crosses the cell's height about once.
    for _ in 0..30_000 {
        e.step(&mut ()).expect("finite");
        let sn = e.snapshot();
        let mut engine = vec![0usize; s.disks.len()];
        for c in e.contacts() {
            if matches!(c.partner, Partner::Wall(_)) {
                engine[c.i] += 1;
            }
        }
        for k in 0..sn.len() {
            let i = sn.id[k];
            let mut brute = 0;
            for w in &s.wall_disks {
                let d = s.separation(sn.pos[k], w.pos);
                if d.length() < sn.radius[k] + w.radius() {
                    brute += 1;
                    if (sn.pos[k] - w.pos).length() > height / 2.0 {
                        across += 1;
                    }
                }
            }
            assert_eq!(engine[i], brute, "disk {i} at t = {}", sn.time);
            seen += brute;
        }
    }
    assert!(
        seen > 100,
        "the gas touches the linings: {seen} contact-steps"
    );
    assert!(across > 0, "some contacts are across the periodic boundary");
}
