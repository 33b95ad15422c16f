//! Checkpoints: a run interrupted after `k` steps, saved to bytes, read back
//! and resumed for `m` more steps is bit-identical to `k + m` uninterrupted
//! steps (positions, velocities, spins, counters, the current contact
//! forces, and every contact report and exit after the checkpoint), for a
//! frictional pile under gravity between walls (with the floor removed at
//! the checkpoint, so pending reports and outflow exits are crossed too) and
//! for a periodic frictional gas. Bad bytes are errors with a message, never
//! panics.

use dem::{Checkpoint, ContactSummary, DemError, DemMode, DemParams, Engine, Observer};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Partner, Periodic, Rect, Scene, Vec2, Wall, GLASS_DENSITY};

/// A triangular stack of `n` disks (radii 0.45-0.5 mm, pitch 1.02 mm) on a
/// floor between two walls, random velocities of 0.01 m/s: within a few
/// milliseconds it settles into a pile with sustained, frictional contacts
/// (eps 0.7 for quick settling, mu 0.5, beta0 0.5; walls eps 0.7, mu 10). Disks whose centre falls below `y = 0.2 mm` leave (none can
/// while the floor is there).
fn pile(n: usize, seed: u64) -> Scene {
    let (cols, pitch) = (10, 1.02e-3);
    let width = cols as f64 * pitch + 0.6e-3;
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut s = Scene::new(Rect::new(
        Vec2::ZERO,
        Vec2::new(width, (n / cols + 2) as f64 * pitch),
    ));
    s.material = Material::new(0.7, 0.5, 0.5);
    let wall = Material::new(0.7, 10.0, 0.5);
    s.add_wall(Wall::vertical("left", 0.0, true, wall));
    s.add_wall(Wall::vertical("right", width, false, wall));
    s.add_wall(Wall::floor("bottom", 0.0, wall));
    s.outflow_y = Some(0.2e-3);
    for k in 0..n {
        let (row, col) = (k / cols, k % cols);
        let shift = if row % 2 == 0 { 0.0 } else { 0.5 * pitch };
        let a = 0.45e-3 + 0.05e-3 * rng.random::<f64>();
        let pos = Vec2::new(
            0.51e-3 + shift + col as f64 * pitch,
            0.51e-3 + row as f64 * pitch * 3f64.sqrt() / 2.0,
        );
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        s.add_disk(
            Disk::with_density(pos, a, GLASS_DENSITY)
                .with_vel(Vec2::new(angle.cos(), angle.sin()) * 0.01)
                .with_spin(50.0 * (rng.random::<f64>() - 0.5)),
        );
    }
    s.validate().expect("the stack is a valid scene");
    s
}

/// `n` disks on a jittered grid in a cell periodic in x and y, no gravity,
/// speeds 0.5 m/s, frictional (eps 0.9, mu 0.5, beta0 0.5).
fn periodic_gas(n: usize, cols: usize, seed: u64) -> Scene {
    let pitch = 1.1e-3;
    let rows = n.div_ceil(cols);
    let mut rng = Pcg64::seed_from_u64(seed);
    let size = Vec2::new(cols as f64 * pitch, rows as f64 * pitch);
    let mut s = Scene::new(Rect::new(Vec2::ZERO, size));
    s.material = Material::new(0.9, 0.5, 0.5);
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    for k in 0..n {
        let (c, r) = (k % cols, k / cols);
        let a = 0.4e-3 + 0.1e-3 * rng.random::<f64>();
        let jitter = pitch / 2.0 - a;
        let pos = Vec2::new(
            (c as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0),
            (r as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0),
        );
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        s.add_disk(
            Disk::with_density(pos, a, GLASS_DENSITY)
                .with_vel(Vec2::new(angle.cos(), angle.sin()) * 0.5)
                .with_spin(100.0 * (rng.random::<f64>() - 0.5)),
        );
    }
    s.validate().expect("the grid is a valid scene");
    s
}

/// Everything an observer sees, as bits (so that `-0.0` and `0.0`, or two
/// NaNs, are told apart).
#[derive(Default, PartialEq, Debug)]
struct Log(Vec<u64>);

fn partner_bits(p: Partner) -> [u64; 2] {
    match p {
        Partner::Disk(j) => [0, j as u64],
        Partner::Wall(w) => [1, w as u64],
    }
}

impl Observer for Log {
    fn on_collision(&mut self, r: &scene::CollisionRecord) {
        self.0.push(10);
        self.0.push(r.i as u64);
        self.0.extend(partner_bits(r.partner));
        self.0.extend(
            [
                r.time,
                r.normal.x,
                r.normal.y,
                r.impulse.x,
                r.impulse.y,
                r.energy_lost,
            ]
            .map(f64::to_bits),
        );
    }
    fn on_contact(&mut self, c: &ContactSummary) {
        self.0.push(11);
        self.0.push(c.i as u64);
        self.0.extend(partner_bits(c.partner));
        self.0.extend(
            [
                c.t_start,
                c.t_end,
                c.normal_start.x,
                c.normal_start.y,
                c.impulse.x,
                c.impulse.y,
                c.energy_lost,
                c.max_overlap,
            ]
            .map(f64::to_bits),
        );
        self.0.push(c.steps);
    }
    fn on_exit(&mut self, id: usize, time: f64) {
        self.0.extend([12, id as u64, time.to_bits()]);
    }
}

/// The engine's observable state as bits: time, every disk, every current
/// contact force, the counters.
fn state_bits(e: &Engine) -> Vec<u64> {
    let s = e.snapshot();
    let mut b = vec![s.time.to_bits()];
    for k in 0..s.len() {
        b.push(s.id[k] as u64);
        b.extend([s.pos[k].x, s.pos[k].y, s.vel[k].x, s.vel[k].y, s.spin[k]].map(f64::to_bits));
    }
    for c in e.contacts() {
        b.push(c.i as u64);
        b.extend(partner_bits(c.partner));
        b.extend(
            [
                c.normal.x, c.normal.y, c.overlap, c.force.x, c.force.y, c.branch.x, c.branch.y,
            ]
            .map(f64::to_bits),
        );
    }
    let st = e.stats();
    b.extend([
        st.steps,
        st.contacts_begun,
        st.contacts_ended,
        st.exits,
        st.detections,
    ]);
    b
}

/// Runs `k` steps, calls `at_k` (e.g. removes a wall), then `m` more steps,
/// either straight on or through a checkpoint written to bytes and read
/// back; returns the final state, the log after step `k` and the engine.
fn run(
    scene: &Scene,
    params: DemParams,
    k: usize,
    m: usize,
    at_k: &dyn Fn(&mut Engine),
    resume: bool,
) -> (Vec<u64>, Log, Engine) {
    let mut e = Engine::new(scene, params).expect("valid scene");
    for _ in 0..k {
        e.step(&mut ()).expect("finite");
    }
    at_k(&mut e);
    if resume {
        let cp = e.checkpoint().expect("spring-dashpot engines checkpoint");
        assert_eq!(cp.time().to_bits(), e.time().to_bits());
        let bytes = cp.to_bytes();
        drop(e);
        let back = Checkpoint::from_bytes(&bytes).expect("the bytes just written read back");
        assert_eq!(back, cp);
        e = Engine::from_checkpoint(&back).expect("a valid checkpoint resumes");
    }
    let mut log = Log::default();
    for _ in 0..m {
        e.step(&mut log).expect("finite");
    }
    (state_bits(&e), log, e)
}

fn assert_resume_is_exact(
    name: &str,
    scene: &Scene,
    params: DemParams,
    k: usize,
    m: usize,
    at_k: &dyn Fn(&mut Engine),
) -> (Log, Engine) {
    let (a, log_a, ea) = run(scene, params, k, m, at_k, false);
    let (b, log_b, eb) = run(scene, params, k, m, at_k, true);
    assert!(a == b, "{name}: the resumed state differs");
    assert!(
        log_a == log_b,
        "{name}: the reports after the checkpoint differ"
    );
    // The whole saved state agrees too (the Verlet list, the contact
    // histories, the intermediate velocities) except one 8-byte word, the
    // count of rapier's candidate pairs at the last detection, which depends
    // on rapier's history and is a diagnostic only (docs/dem.md,
    // "Checkpoints"); and so the final 8 bytes, the hash.
    let (ba, bb) = (
        ea.checkpoint().unwrap().to_bytes(),
        eb.checkpoint().unwrap().to_bytes(),
    );
    assert_eq!(ba.len(), bb.len(), "{name}");
    let body = ba.len() - 8;
    let diffs: Vec<usize> = (0..body).filter(|&i| ba[i] != bb[i]).collect();
    if let (Some(first), Some(last)) = (diffs.first(), diffs.last()) {
        assert!(last - first < 8, "{name}: saved states differ at {diffs:?}");
        assert_ne!(ea.stats().broad_phase_pairs, eb.stats().broad_phase_pairs);
    }
    (log_b, eb)
}

/// A pile under gravity with friction and walls: checkpoint in the middle
/// of sustained contacts, resumed bit for bit.
#[test]
fn resumed_pile_is_bit_identical() {
    let s = pile(60, 3);
    let params = DemParams {
        t_c: 1e-4,
        ..Default::default()
    };
    let (log, e) = assert_resume_is_exact("pile", &s, params, 5000, 3000, &|_| {});
    assert!(!log.0.is_empty(), "contacts ended after the checkpoint");
    // 55 live contacts among the 60 disks at 16 ms (measured); at least 20
    // carry their spring histories across the checkpoint.
    let live = e.contacts().count();
    assert!(live >= 20, "the pile has sustained contacts: {live}");
    assert!(
        e.stats().detections > 1,
        "detections ran after the checkpoint"
    );
}

/// The floor is removed and the materials changed right before the
/// checkpoint: the floor's contacts' reports are pending in the saved state,
/// the pile then falls through the outflow with the new materials.
#[test]
fn resumed_fall_after_wall_removal_is_bit_identical() {
    let s = pile(60, 5);
    let params = DemParams {
        t_c: 1e-4,
        ..Default::default()
    };
    // The pipe experiment's switch at t = 0: the floor goes and the
    // materials change; the checkpoint must carry the new ones.
    let remove_floor = |e: &mut Engine| {
        e.remove_wall(2).expect("the floor exists");
        let wall = Material::new(0.95, 2.0, 0.3);
        e.set_materials(Material::new(0.9, 0.3, 0.2), &[wall; 3])
            .expect("valid materials");
    };
    let (log, e) = assert_resume_is_exact("fall", &s, params, 1500, 5000, &remove_floor);
    // 12: the tag of an exit in the log; the floor's pending reports come
    // first, at the first step after the checkpoint.
    assert!(log.0.contains(&12), "disks left through the outflow");
    assert!(e.stats().exits > 0);
}

/// A periodic frictional gas: detections every few dozen steps, ghosts
/// across both boundaries.
#[test]
fn resumed_periodic_gas_is_bit_identical() {
    let s = periodic_gas(100, 10, 9);
    let (log, e) = assert_resume_is_exact("gas", &s, DemParams::default(), 1500, 1500, &|_| {});
    assert!(!log.0.is_empty(), "collisions after the checkpoint");
    // 0.5 m/s moves a disk the half skin (0.04 mm) in 400 steps: several
    // detections in 3000 steps.
    assert!(e.stats().detections >= 5, "detections after the checkpoint");
}

/// A checkpoint survives serde (here JSON) and is checked on the way in.
#[test]
fn checkpoint_serde_round_trip() {
    let s = periodic_gas(20, 5, 1);
    let mut e = Engine::new(&s, DemParams::default()).unwrap();
    for _ in 0..300 {
        e.step(&mut ()).unwrap();
    }
    let cp = e.checkpoint().unwrap();
    let text = serde_json::to_string(&cp).unwrap();
    let back: Checkpoint = serde_json::from_str(&text).unwrap();
    assert_eq!(back, cp);
    let err = serde_json::from_str::<Checkpoint>("[1, 2, 3]").unwrap_err();
    assert!(
        err.to_string().contains("unreadable DEM checkpoint"),
        "{err}"
    );
}

/// FNV-1a 64 as the format specifies, to forge payloads with a valid hash.
fn rehash(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &bytes[..n] {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    bytes[n..].copy_from_slice(&h.to_le_bytes());
}

fn small() -> Vec<u8> {
    let s = pile(6, 2);
    let mut e = Engine::new(
        &s,
        DemParams {
            t_c: 1e-4,
            ..Default::default()
        },
    )
    .unwrap();
    for _ in 0..200 {
        e.step(&mut ()).unwrap();
    }
    e.checkpoint().unwrap().to_bytes()
}

fn msg(bytes: &[u8]) -> String {
    match Checkpoint::from_bytes(bytes) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// Bad bytes: each kind of damage gives its message.
#[test]
fn bad_bytes_are_errors() {
    let good = small();
    assert_eq!(
        msg(b""),
        "unreadable DEM checkpoint: the bytes do not start with the magic header, expected a DEM checkpoint written by Checkpoint::to_bytes (header GRDEMCKP)"
    );
    assert_eq!(msg(b"not a checkpoint at all"), msg(b""));
    assert_eq!(
        msg(&good[..14]),
        "unreadable DEM checkpoint: only 14 bytes, expected at least a header, a version and a hash (20 bytes)"
    );
    let mut v3 = good.clone();
    v3[8] = 3;
    assert_eq!(
        msg(&v3),
        "unreadable DEM checkpoint: format version 3, expected format version 2 (the one this build reads)"
    );
    let hash = "unreadable DEM checkpoint: the hash does not match the contents (truncated or corrupted bytes), expected the bytes exactly as Checkpoint::to_bytes wrote them";
    assert_eq!(msg(&good[..good.len() - 1]), hash);
    let mut flipped = good.clone();
    flipped[good.len() / 2] ^= 0x10;
    assert_eq!(msg(&flipped), hash);
    let mut longer = good[..good.len() - 8].to_vec();
    longer.extend([0; 16]);
    rehash(&mut longer);
    assert_eq!(
        msg(&longer),
        "unreadable DEM checkpoint: 8 bytes left after the state, expected nothing after the state"
    );
    // A payload cut short but re-hashed.
    let mut cut = good[..good.len() / 2].to_vec();
    cut.extend([0; 8]);
    rehash(&mut cut);
    assert!(
        matches!(
            Checkpoint::from_bytes(&cut),
            Err(DemError::Checkpoint { .. })
        ),
        "{}",
        msg(&cut)
    );
    // The rapier-native mode cannot be saved.
    let s = pile(6, 2);
    let native = Engine::new(
        &s,
        DemParams {
            mode: DemMode::RapierNative,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        native.checkpoint().unwrap_err(),
        DemError::NoCheckpoint {
            mode: "rapier-native"
        }
    );
    assert_eq!(
        native.checkpoint().unwrap_err().to_string(),
        "the rapier-native mode cannot be checkpointed (rapier's solver state is not saved), expected the spring-dashpot mode"
    );
}

/// Every single-byte change of the payload (with the hash recomputed, so it
/// reaches the decoder) either decodes to an engine that steps without a
/// panic or is refused with an error; never a panic.
#[test]
fn forged_payloads_never_panic() {
    let good = small();
    let payload = 12..good.len() - 8;
    let (mut refused, mut accepted) = (0, 0);
    for at in payload {
        for v in [0x00u8, 0xff, 0x01, 0x80] {
            if good[at] == v {
                continue;
            }
            let mut b = good.clone();
            b[at] = v;
            rehash(&mut b);
            match Checkpoint::from_bytes(&b) {
                Err(e) => {
                    assert!(
                        e.to_string().starts_with("unreadable DEM checkpoint")
                            || e.to_string().contains("DEM parameter")
                            || e.to_string()
                                .contains("cannot be used by the spring-dashpot")
                            || e.to_string().contains("cannot be checkpointed"),
                        "{e}"
                    );
                    refused += 1;
                }
                Ok(cp) => {
                    let mut e = Engine::from_checkpoint(&cp).expect("checked bytes resume");
                    for _ in 0..3 {
                        if e.step(&mut ()).is_err() {
                            break;
                        }
                    }
                    accepted += 1;
                }
            }
        }
    }
    // Both happen: most bytes are float bits (any value decodes), lengths,
    // indices and flags are checked.
    assert!(
        refused > 100 && accepted > 100,
        "{refused} refused, {accepted} accepted"
    );
}
