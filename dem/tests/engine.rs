//! Engine invariants on many-disk scenes: determinism, an exact contact set
//! despite the Verlet skin (also across periodic boundaries), outflow and
//! wall removal, and the energy books of the contact records.

use dem::{ContactSummary, DemParams, Engine, Observer};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Partner, Periodic, Rect, Scene, Snapshot, Vec2, Wall, GLASS_DENSITY};
use std::collections::BTreeSet;

/// `n` disks of radius 0.4-0.5 mm on a jittered grid of pitch 1.1 mm in a
/// box `cols` wide, random velocities of `speed` m/s, seeded.
fn gas(n: usize, cols: usize, speed: f64, seed: u64, periodic_x: bool) -> Scene {
    let pitch = 1.1e-3;
    let rows = n.div_ceil(cols);
    let mut rng = Pcg64::seed_from_u64(seed);
    let width = cols as f64 * pitch;
    let height = (rows as f64 + 1.0) * pitch;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, height)));
    s.material = Material::new(0.9, 0.5, 0.5);
    if periodic_x {
        s.periodic = Periodic { x: true, y: false };
    } else {
        s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
        s.add_wall(Wall::vertical("right", width, false, Material::FIG1_WALL));
    }
    s.add_wall(Wall::floor("bottom", 0.0, Material::new(0.9, 0.5, 0.5)));
    let top = Wall::new(
        "top",
        Vec2::new(0.0, height),
        Vec2::NEG_Y,
        Material::new(0.9, 0.5, 0.5),
        scene::WallRole::Other,
    );
    s.add_wall(top);
    for k in 0..n {
        let (c, r) = (k % cols, k / cols);
        let a = 0.4e-3 + 0.1e-3 * rng.random::<f64>();
        let jitter = pitch / 2.0 - a;
        let pos = Vec2::new(
            (c as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0),
            (r as f64 + 1.0) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0),
        );
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        let v = Vec2::new(angle.cos(), angle.sin()) * speed;
        s.add_disk(
            Disk::with_density(pos, a, GLASS_DENSITY)
                .with_vel(v)
                .with_spin(100.0 * (rng.random::<f64>() - 0.5)),
        );
    }
    s.validate().expect("the generator makes valid scenes");
    s
}

fn bits(s: &Snapshot) -> Vec<u64> {
    let mut b = Vec::new();
    for k in 0..s.len() {
        b.extend([s.pos[k].x, s.pos[k].y, s.vel[k].x, s.vel[k].y, s.spin[k]].map(f64::to_bits));
    }
    b
}

/// The same scene gives the same bits: positions, velocities, spins and
/// counters after 3000 steps, with walls and with a periodic direction.
#[test]
fn same_scene_same_bits() {
    for periodic in [false, true] {
        let s = gas(120, 12, 0.5, 11, periodic);
        let run = || {
            let mut e = Engine::new(&s, DemParams::default()).expect("valid");
            for _ in 0..3000 {
                e.step(&mut ()).expect("finite");
            }
            (bits(&e.snapshot()), e.stats())
        };
        let (a, sa) = run();
        let (b, sb) = run();
        assert_eq!(sa, sb);
        assert!(a == b, "periodic {periodic}: runs differ");
        assert!(sa.contacts_ended > 0, "the scene has collisions");
    }
}

/// Every overlapping pair, by brute force over all pairs (minimum image).
/// A sortable key of a contact: disk, 0 for a disk partner or 1 for a wall,
/// partner index.
fn key(i: usize, p: Partner) -> (usize, u8, usize) {
    match p {
        Partner::Disk(j) => (i, 0, j),
        Partner::Wall(w) => (i, 1, w),
    }
}

fn brute_force(s: &Scene, snap: &Snapshot) -> BTreeSet<(usize, u8, usize)> {
    let mut out = BTreeSet::new();
    let size = s.domain.size();
    for a in 0..snap.len() {
        for b in a + 1..snap.len() {
            let mut d = snap.pos[a] - snap.pos[b];
            if s.periodic.x {
                d.x -= size.x * (d.x / size.x).round();
            }
            if d.length() < snap.radius[a] + snap.radius[b] {
                out.insert(key(
                    snap.id[a].min(snap.id[b]),
                    Partner::Disk(snap.id[a].max(snap.id[b])),
                ));
            }
        }
        for (w, wall) in s.walls.iter().enumerate() {
            if wall.distance(snap.pos[a]) < snap.radius[a] {
                out.insert(key(snap.id[a], Partner::Wall(w)));
            }
        }
    }
    out
}

/// With the Verlet skin rapier's detection runs only now and then, yet the
/// set of live contacts equals the brute-force set of overlapping pairs at
/// every step (walls and a periodic direction, fast disks so that the
/// list is rebuilt often). Exactness is the claim, so the bound is zero
/// differences.
#[test]
fn skin_keeps_the_contact_set_exact() {
    for periodic in [false, true] {
        let s = gas(100, 10, 2.0, 5, periodic);
        let mut e = Engine::new(&s, DemParams::default()).expect("valid");
        let mut seen = 0;
        for step in 0..4000 {
            e.step(&mut ()).expect("finite");
            let live: BTreeSet<_> = e.contacts().map(|c| key(c.i, c.partner)).collect();
            let truth = brute_force(&s, &e.snapshot());
            assert_eq!(live, truth, "periodic {periodic}, step {step}");
            seen += live.len();
        }
        let st = e.stats();
        assert!(
            st.detections > 5 && st.detections < st.steps / 5,
            "detections {}",
            st.detections
        );
        assert!(seen > 1000, "contacts were tested ({seen} contact-steps)");
    }
}

/// Two disks approaching across the periodic boundary collide through the
/// ghost colliders: head-on at 0.1 m/s, they rebound with eps.
#[test]
fn periodic_pair_collides_across_the_boundary() {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.01, 0.01)));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    s.material = Material::new(0.9, 0.5, 0.5);
    let a = 0.5e-3;
    s.add_disk(
        Disk::with_density(Vec2::new(a + 1e-6, 0.005), a, GLASS_DENSITY)
            .with_vel(Vec2::new(-0.05, 0.0)),
    );
    s.add_disk(
        Disk::with_density(Vec2::new(0.01 - a - 1e-6, 0.005), a, GLASS_DENSITY)
            .with_vel(Vec2::new(0.05, 0.0)),
    );
    let mut e = Engine::new(&s, DemParams::default()).expect("valid");
    struct Catch(Vec<ContactSummary>);
    impl Observer for Catch {
        fn on_contact(&mut self, c: &ContactSummary) {
            self.0.push(*c);
        }
    }
    let mut c = Catch(Vec::new());
    e.run_until(2e-4, &mut c).expect("finite");
    assert_eq!(c.0.len(), 1);
    assert_eq!(c.0[0].partner, Partner::Disk(1));
    let v = e.snapshot().vel;
    // Realised eps within 0.2% (as for any binary impact, normal_impact.rs).
    let eps = (v[0].x - v[1].x) / 0.1;
    assert!((eps / 0.9 - 1.0).abs() < 2e-3, "eps {eps}");
    // The normal points from disk 1 to disk 0 through the boundary: +x.
    assert!((c.0[0].normal_start.x - 1.0).abs() < 1e-9);
}

#[derive(Default)]
struct Books {
    lost: f64,
    exits: Vec<usize>,
    records: usize,
}
impl Observer for Books {
    fn on_collision(&mut self, r: &scene::CollisionRecord) {
        assert!(r.energy_lost >= 0.0);
        self.records += 1;
    }
    fn on_contact(&mut self, c: &ContactSummary) {
        self.lost += c.energy_lost;
    }
    fn on_exit(&mut self, id: usize, _time: f64) {
        self.exits.push(id);
    }
}

fn energy(s: &Snapshot, g: Vec2) -> f64 {
    (0..s.len())
        .map(|k| {
            let i = 0.5 * s.mass[k] * s.radius[k] * s.radius[k];
            0.5 * s.mass[k] * s.vel[k].length_squared() + 0.5 * i * s.spin[k] * s.spin[k]
                - s.mass[k] * g.dot(s.pos[k])
        })
        .sum()
}

/// The records' energies balance the books: at a moment without live
/// contacts, initial energy = final energy + the sum of energy lost over
/// all ended contacts (kinetic and potential; every kick's work is counted
/// exactly, and gravity's kicks are exact too). Round-off bound: 1e-9 of
/// the initial energy.
#[test]
fn energy_books_balance() {
    let s = gas(60, 10, 0.3, 3, false);
    let mut e = Engine::new(&s, DemParams::default()).expect("valid");
    let e0 = energy(&e.snapshot(), s.gravity);
    let mut b = Books::default();
    let mut checked = 0;
    for _ in 0..20_000 {
        e.step(&mut b).expect("finite");
        if e.contacts().count() == 0 && b.records > 0 {
            let now = energy(&e.snapshot(), s.gravity);
            assert!(
                (e0 - now - b.lost).abs() < 1e-9 * e0,
                "{e0} = {now} + {}",
                b.lost
            );
            checked += 1;
        }
    }
    assert!(
        checked > 100 && b.lost > 0.0,
        "checked {checked} times, lost {}",
        b.lost
    );
}

/// A pipe's bottom removed: the disks fall out through the outflow, each
/// reported once; the contacts with the bottom end at the removal and are
/// reported at the next step.
#[test]
fn bottom_removal_and_outflow() {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(5e-3, 0.01)));
    s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    s.add_wall(Wall::vertical("right", 5e-3, false, Material::FIG1_WALL));
    let bottom = s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    for k in 0..5 {
        s.add_disk(Disk::with_density(
            Vec2::new((k as f64 + 0.5) * 1e-3, 0.5e-3),
            0.5e-3,
            GLASS_DENSITY,
        ));
    }
    s.outflow_y = Some(-2e-3);
    let mut e = Engine::new(&s, DemParams::default()).expect("valid");
    let mut b = Books::default();
    e.run_until(1e-3, &mut b).expect("finite");
    let on_bottom = e
        .contacts()
        .filter(|c| c.partner == Partner::Wall(bottom))
        .count();
    assert_eq!(on_bottom, 5, "resting on the bottom");
    let before = b.records;
    e.remove_wall(bottom).expect("the bottom exists");
    e.step(&mut b).expect("finite");
    assert!(b.records >= before + 5, "the bottom contacts were reported");
    // Free fall of 2.5 mm takes sqrt(2 * 2.5e-3 / 9.81) = 23 ms; run 40 ms.
    e.run_until(41e-3, &mut b).expect("finite");
    b.exits.sort_unstable();
    assert_eq!(b.exits, vec![0, 1, 2, 3, 4]);
    assert_eq!(e.stats().exits, 5);
    assert!(e.snapshot().is_empty());
    assert_eq!(e.contacts().count(), 0);
}

/// Regression: rapier fattens every BVH leaf by 4% of its length unit, which
/// its collision pipeline fixes at 1 m. With millimetre disks every fat box
/// then overlapped every other, each detection after the first walked all
/// N^2 / 2 leaf pairs of the tree, and one detection of 1600 disks took
/// 0.7 s. The detector now scales the rapier world to unit diameters: a
/// detection of the same packing takes about 0.5 ms. Ten detections (skin
/// zero: one per step) must take less than 1 s: 200 times the fixed cost,
/// a fraction of the broken one (7 s on an idle machine, 26 s on a loaded
/// one). The broad phase hands about 3 pairs per disk to the narrow phase
/// (six neighbours, the walls); bound 8 N.
#[test]
fn detection_stays_linear_in_n() {
    let n = 1600;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(21e-3, 80e-3)));
    s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    s.add_wall(Wall::vertical("right", 21e-3, false, Material::FIG1_WALL));
    s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    let dy = 1e-3 * 3f64.sqrt() / 2.0;
    for k in 0..n {
        let (row, col) = (k / 20, k % 20);
        let x = 0.5e-3 + col as f64 * 1e-3 + if row % 2 == 1 { 0.5e-3 } else { 0.0 };
        s.add_disk(Disk::with_density(
            Vec2::new(x, 0.5e-3 + row as f64 * dy),
            0.49e-3,
            GLASS_DENSITY,
        ));
    }
    let p = DemParams {
        skin_fraction: 0.0,
        ..Default::default()
    };
    let mut e = Engine::new(&s, p).expect("valid");
    let start = std::time::Instant::now();
    for _ in 0..10 {
        e.step(&mut ()).expect("finite");
    }
    let elapsed = start.elapsed().as_secs_f64();
    assert_eq!(e.stats().detections, 11);
    assert!(elapsed < 1.0, "10 detections of {n} disks took {elapsed} s");
    let pairs = e.stats().broad_phase_pairs;
    assert!(
        pairs > n as u64 && pairs < 8 * n as u64,
        "{pairs} broad-phase pairs for {n} disks"
    );
}
