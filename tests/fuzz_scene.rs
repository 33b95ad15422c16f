//! Fuzzing scene validation: arbitrary disks, walls, domains and materials,
//! with NaN, infinities, zeros, negatives and extreme magnitudes, through
//! `Scene::validate`, `ed::Engine::new` and `dem::Engine::new`. No input may
//! make any of them panic (proptest turns a panic into a failing case and
//! shrinks it), and both engines must refuse every scene that
//! `Scene::validate` refuses (each validates the scene first).
//!
//! Arbitrary scenes are mostly refused, so a second property builds boxed
//! scenes that are well-posed but for fuzzed numbers: validation must refuse
//! exactly the non-finite or out-of-range ones, and the accepted ones are
//! stepped (ED for 1 ms, DEM for ten steps) without a panic or an overlap.
//!
//! Bounded: 192 + 128 cases of at most 8 disks, well under a second in all
//! in release.

use proptest::prelude::*;
use scene::{Ball, Disk, HalfSpace, Material, Periodic, Rect, Scene, Vec2, Wall, WallRole};

/// A number that is sometimes ordinary, sometimes an edge case.
fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0..2.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(1e-300),
        1 => Just(1e300),
        1 => any::<f64>(),
    ]
}

/// A positive size, mostly plausible (radius or mass).
fn size() -> impl Strategy<Value = f64> {
    prop_oneof![6 => 1e-3..0.2f64, 1 => num()]
}

fn vec2() -> impl Strategy<Value = Vec2> {
    (num(), num()).prop_map(|(x, y)| Vec2::new(x, y))
}

fn material() -> impl Strategy<Value = Material> {
    prop_oneof![
        3 => (0.0..=1.0f64, 0.0..2.0f64, -1.0..=1.0f64)
            .prop_map(|(e, m, b)| Material::new(e, m, b)),
        1 => (num(), num(), num()).prop_map(|(e, m, b)| Material::new(e, m, b)),
    ]
}

fn disk() -> impl Strategy<Value = Disk> {
    (
        prop_oneof![3 => (-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y)| Vec2::new(x, y)), 1 => vec2()],
        size(),
        size(),
        vec2(),
        num(),
    )
        .prop_map(|(pos, r, m, vel, spin)| {
            let mut d = Disk::new(Vec2::ZERO, 0.1, 1.0);
            d.pos = pos;
            d.ball = Ball::new(r);
            d.mass = m;
            d.vel = vel;
            d.spin = spin;
            d
        })
}

fn wall() -> impl Strategy<Value = Wall> {
    (
        vec2(),
        // Normals: the axes, arbitrary directions, and unnormalised or
        // non-finite vectors set directly (bypassing `Wall::new`'s
        // normalisation).
        prop_oneof![
            Just(Vec2::X),
            Just(Vec2::NEG_X),
            Just(Vec2::Y),
            Just(Vec2::NEG_Y),
            vec2()
        ],
        any::<bool>(),
        material(),
        prop_oneof![
            Just(WallRole::Side),
            Just(WallRole::Bottom),
            Just(WallRole::Other)
        ],
    )
        .prop_map(|(p, n, raw, m, role)| {
            let mut w = Wall::new("fuzz", p, n, m, role);
            if raw {
                w.shape = HalfSpace::new(n);
            }
            w
        })
}

fn scene() -> impl Strategy<Value = Scene> {
    (
        prop_oneof![
            3 => Just(Rect::new(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0))),
            1 => (vec2(), vec2()).prop_map(|(a, b)| Rect { min: a, max: b }),
        ],
        prop::collection::vec(disk(), 0..6),
        prop::collection::vec(wall(), 0..4),
        (any::<bool>(), any::<bool>()),
        vec2(),
        prop::option::of(num()),
        material(),
    )
        .prop_map(
            |(domain, disks, walls, (px, py), gravity, outflow_y, material)| {
                let mut s = Scene::new(domain);
                s.disks = disks;
                s.walls = walls;
                s.periodic = Periodic { x: px, y: py };
                s.gravity = gravity;
                s.outflow_y = outflow_y;
                s.material = material;
                s
            },
        )
}

/// `cases` cases from a fixed seed (the same inputs on every run, so CI is
/// reproducible), without regression files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5CE4E),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(192))]

    #[test]
    fn no_scene_panics_validation_or_the_engines(
        s in scene(),
        t_c in prop_oneof![3 => Just(0.0), 1 => num()],
        dem_t_c in prop_oneof![3 => 1e-6..1e-4f64, 1 => num()],
        dt_fraction in prop_oneof![3 => 10.0..100.0f64, 1 => num()],
    ) {
        let valid = s.validate();
        let ed = ed::Engine::new(&s, ed::EdParams { t_c, ..ed::EdParams::default() });
        let dem = dem::Engine::new(
            &s,
            dem::DemParams { t_c: dem_t_c, dt_fraction, ..dem::DemParams::default() },
        );
        if let Err(e) = &valid {
            // The engines validate the scene before anything else.
            prop_assert!(ed.is_err(), "ED accepted a scene validate refused: {e}");
            prop_assert!(dem.is_err(), "DEM accepted a scene validate refused: {e}");
            // Messages are one readable line.
            prop_assert!(!e.to_string().is_empty() && !e.to_string().contains('\n'));
        }
        if let Ok(engine) = ed {
            // A scene both accept is one of finite disks without overlap.
            prop_assert!(valid.is_ok());
            prop_assert!(engine.check().is_empty(), "overlaps in a validated scene");
            let snap = engine.snapshot();
            prop_assert_eq!(snap.len(), s.disks.len());
            prop_assert!(snap.pos.iter().all(|p| p.is_finite()));
        }
    }
}

/// A scene that is mostly well-posed: disks on a grid of pitch 0.5 m (so
/// radii up to 0.2 m never overlap) in a box of four walls, with
/// velocities, spins, masses, materials and gravity fuzzed (edge cases
/// included), so that the engines get past validation and are stepped.
fn boxed_scene() -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec(
            (
                0usize..36,
                1e-3..0.2f64,
                prop_oneof![4 => 1e-3..10.0f64, 1 => num()],
                prop_oneof![4 => (-1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y)| Vec2::new(x, y)), 1 => vec2()],
                prop_oneof![4 => -10.0..10.0f64, 1 => num()],
            ),
            1..8,
        ),
        material(),
        material(),
        prop_oneof![3 => Just(Vec2::new(0.0, -9.81)), 1 => vec2()],
    )
        .prop_map(|(disks, m, wm, gravity)| {
            let mut s = Scene::new(Rect::new(Vec2::new(-1.5, -1.5), Vec2::new(1.5, 1.5)));
            s.material = m;
            s.gravity = gravity;
            let mut used = Vec::new();
            for (cell, r, mass, vel, spin) in disks {
                if used.contains(&cell) {
                    continue;
                }
                used.push(cell);
                let pos = Vec2::new(
                    -1.25 + 0.5 * (cell % 6) as f64,
                    -1.25 + 0.5 * (cell / 6) as f64,
                );
                let mut d = Disk::new(pos, r, 1.0);
                d.mass = mass;
                d.vel = vel;
                d.spin = spin;
                s.disks.push(d);
            }
            s.walls = vec![
                Wall::floor("bottom", -1.5, wm),
                Wall::new("top", Vec2::new(0.0, 1.5), Vec2::NEG_Y, wm, WallRole::Other),
                Wall::vertical("left", -1.5, true, wm),
                Wall::vertical("right", 1.5, false, wm),
            ];
            s
        })
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn no_boxed_scene_panics_the_engines_when_stepped(
        s in boxed_scene(),
        t_c in prop_oneof![Just(0.0), Just(1e-6), num()],
    ) {
        let valid = s.validate();
        let finite = s.disks.iter().all(|d| {
            d.mass.is_finite() && d.mass > 0.0 && d.vel.is_finite() && d.spin.is_finite()
        }) && s.gravity.is_finite();
        let materials_ok = [s.material, s.walls[0].material].iter().all(|m| {
            (0.0..=1.0).contains(&m.eps)
                && m.mu.is_finite()
                && m.mu >= 0.0
                && (-1.0..=1.0).contains(&m.beta0)
        });
        // The grid rules out overlaps and wall crossings: what is left to
        // refuse is exactly a non-finite or non-positive number or a
        // material out of range.
        prop_assert_eq!(valid.is_ok(), finite && materials_ok, "{:?}", valid);
        let ed = ed::Engine::new(&s, ed::EdParams { t_c, ..ed::EdParams::default() });
        if let Ok(mut e) = ed {
            prop_assert!(valid.is_ok());
            // A short run: at most a few thousand events at these speeds;
            // errors (a collapse) are allowed, panics and overlaps are not.
            // Overlaps are checked where the motion is representable:
            // validation accepts any finite gravity and speed, but at
            // |g| ~ 1e308 m/s^2 a millisecond of free flight overflows f64,
            // which no engine can step (a limitation of the scene's
            // validation, not of the stepping).
            let plausible = s.gravity.length() <= 1e3
                && s.disks.iter().all(|d| d.vel.length() <= 1e3 && d.spin.abs() <= 1e6);
            if e.run_until(1e-3, &mut ()).is_ok() && plausible {
                prop_assert!(e.check().iter().all(|o| o.relative() < 1e-6));
                prop_assert!(e.snapshot().pos.iter().all(|p| p.is_finite()));
            }
        }
        let dem = dem::Engine::new(&s, dem::DemParams::default());
        if let Ok(mut d) = dem {
            prop_assert!(valid.is_ok());
            for _ in 0..10 {
                if d.step(&mut ()).is_err() {
                    break;
                }
            }
        }
    }
}
