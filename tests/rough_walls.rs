//! Rough walls in the pipe experiment (issue "Rough walls and the paper's
//! open problems"): the pipe-fall scenario with `wall = rough`, its packing
//! in both engines, and the outputs.
//!
//! - A short rough-wall pipe fall (200 disks, 3 ms) runs through the
//!   scenario: no overlap, the energy balance closes, nobody leaves, the
//!   outputs record the wall parameters, the snapshots count the moving
//!   disks only and none of them lies behind a row.
//! - The same packing in the event-driven engine, checked at every 0.25 ms:
//!   no disk overlaps a wall disk (beyond round-off) and no disk centre
//!   comes closer to a flat wall than the row allows
//!   ([`scene::rough_wall::closest_approach`] of the smallest disk), which
//!   a disk tunnelling through the row would violate.
//! - The same packing in the soft-sphere engine: the wall disks' centres
//!   stay bit-identical and no disk passes a row.
//! - (`#[ignore]`, long) the paper's 1600 disks between rough walls for
//!   45 ms in the event-driven engine: no disk ever passes a row.

use compare::output::read_csv;
use compare::scenario::pipe_fall::params::WallKind;
use compare::scenario::pipe_fall::{run, PipeFallParams};
use scene::packing::pipe_packing;
use scene::rough_wall::closest_approach;
use scene::{Scene, Snapshot, WallDisk, WallRole};
use std::path::PathBuf;

/// 200 disks (ten layers of the paper's pipe) between rough walls of
/// polydisperse wall disks, 3 ms.
fn params() -> PipeFallParams {
    PipeFallParams {
        n: 200,
        t_end_ms: 3.0,
        seed: 5,
        wall: WallKind::Rough,
        wall_w0_mm: 0.2,
        wall_seed: 2,
        ..PipeFallParams::default()
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rough-walls-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// For each side wall, the smallest distance from its line a disk centre
/// of radius `a_min` can have in front of its row.
fn row_bounds(scene: &Scene, a_min: f64) -> Vec<(usize, f64)> {
    scene
        .walls
        .iter()
        .enumerate()
        .filter(|(_, w)| w.role == WallRole::Side)
        .map(|(k, w)| {
            let row: Vec<WallDisk> = scene
                .wall_disks
                .iter()
                .filter(|d| d.wall == k)
                .copied()
                .collect();
            (k, closest_approach(&row, w, a_min))
        })
        .collect()
}

/// The deepest overlap of a disk of `snap` with a wall disk of `scene`,
/// relative to the contact distance (0 if none), and the number of disk
/// centres closer to a side wall than its row allows.
fn against_rows(scene: &Scene, snap: &Snapshot, bounds: &[(usize, f64)]) -> (f64, usize) {
    let mut deepest = 0.0f64;
    let mut behind = 0;
    for (p, &a) in snap.pos.iter().zip(&snap.radius) {
        for w in &scene.wall_disks {
            let s = a + w.radius();
            let d = (*p - w.pos).length();
            if d < s {
                deepest = deepest.max((s - d) / s);
            }
        }
        for &(k, bound) in bounds {
            // 1e-12 relative: round-off of a position some 0.1 m from the
            // origin is 1e-17 m, far below; a disk behind a row is at
            // least 0.1 mm (the pocket depth) too close.
            if scene.walls[k].distance(*p) < bound * (1.0 - 1e-12) {
                behind += 1;
            }
        }
    }
    (deepest, behind)
}

#[test]
fn a_short_rough_wall_fall_runs_and_records_its_walls() {
    let dir = out_dir("short");
    let p = params();
    let r = run(&p, &dir, &()).unwrap();
    assert_eq!(r.exits, 0);
    // As for flat walls (compare/tests/pipe_fall_fast.rs): no overlap
    // beyond the packing's contact gap (1e-9), wall disks included (the
    // engine's check covers them), and the energy balance to round-off.
    assert!(r.max_overlap_rel < 1e-9, "overlap {:e}", r.max_overlap_rel);
    assert!(r.max_balance_rel < 1e-9, "balance {:e}", r.max_balance_rel);
    // The pile rubs on the rough walls and dissipates: after the dynamic
    // preparation it falls quietly at first (the geometric packing's
    // picometre gaps gave some 1000 collisions in 3 ms, the prepared pile
    // about 800), but every disk still collides several times on average.
    assert!(
        r.collisions > 2 * p.n as u64 && r.e_diss > 0.0,
        "{} collisions",
        r.collisions
    );

    // The wall parameters are in params.toml and in every CSV's header.
    let toml = std::fs::read_to_string(dir.join("params.toml")).unwrap();
    for line in [
        "wall = \"rough\"",
        "wall_d_mm = 1.0",
        "wall_spacing_mm = 1.0",
        "wall_w0_mm = 0.2",
        "wall_recess_mm = 0.0",
        "wall_seed = 2",
        "phi0 = 0.0",
    ] {
        assert!(toml.lines().any(|l| l == line), "{line} not in\n{toml}");
    }
    assert_eq!(PipeFallParams::from_toml(&toml).unwrap(), p);
    let table = read_csv(&dir.join("snapshots.csv")).unwrap();
    assert_eq!(PipeFallParams::from_toml(&table.params).unwrap(), p);
    let (head, rows) = (&table.header, &table.rows);
    let text = r.summary().text.join("\n");
    assert!(text.contains("walls: rough"), "{text}");
    assert!(dir.join("fig1.png").exists());

    // The snapshots hold the 200 moving disks only, and none lies behind
    // a row (the scene rebuilt from the same parameters: same bits).
    let scene = pipe_packing(&p.packing()).unwrap().scene;
    // Two rows of 1 mm centres from the outflow level to the domain's top.
    let per_row = ((scene.domain.max.y - scene.outflow_y.unwrap()) / 1e-3).ceil() as usize + 1;
    assert_eq!(scene.wall_disks.len(), 2 * per_row);
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    let (ct, cx, cy, cr) = (col("t_ms"), col("x_mm"), col("y_mm"), col("radius_mm"));
    let a_min = scene.disks.iter().map(|d| d.radius()).fold(1.0, f64::min);
    let bounds = row_bounds(&scene, a_min);
    let mut times: Vec<&str> = rows.iter().map(|r| r[ct].as_str()).collect();
    times.dedup();
    assert_eq!(times.len(), 5, "five panels");
    for t in times {
        let panel: Vec<&Vec<String>> = rows.iter().filter(|r| r[ct] == t).collect();
        assert_eq!(panel.len(), 200, "at {t} ms");
        let snap = Snapshot {
            time: 0.0,
            id: (0..panel.len()).collect(),
            pos: panel
                .iter()
                .map(|r| {
                    scene::Vec2::new(
                        r[cx].parse::<f64>().unwrap() * 1e-3,
                        r[cy].parse::<f64>().unwrap() * 1e-3,
                    )
                })
                .collect(),
            vel: vec![scene::Vec2::ZERO; panel.len()],
            spin: vec![0.0; panel.len()],
            radius: panel
                .iter()
                .map(|r| r[cr].parse::<f64>().unwrap() * 1e-3)
                .collect(),
            mass: vec![1.0; panel.len()],
        };
        // The CSV holds shortest round-trip numbers, converted mm -> m:
        // 1e-15 relative, far below the overlaps this would catch.
        let (deepest, behind) = against_rows(&scene, &snap, &bounds);
        assert!(deepest < 1e-9, "at {t} ms: overlap {deepest:e}");
        assert_eq!(behind, 0, "at {t} ms");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs the event-driven engine on the rough-wall packing of `p` (the
/// scenario's protocol: bottom removed, the real materials on) to `t_end`,
/// checking every `every` s; returns the deepest relative overlap with a
/// wall disk seen.
fn ed_fall(p: &PipeFallParams, every: f64) -> f64 {
    let scene = pipe_packing(&p.packing()).unwrap().scene;
    let mut e = ed::Engine::new(
        &scene,
        ed::EdParams {
            t_c: p.t_c_s,
            ..ed::EdParams::default()
        },
    )
    .unwrap();
    let bottom = scene.wall_with_role(WallRole::Bottom).unwrap();
    e.remove_wall(bottom).unwrap();
    e.set_materials(
        p.disk_material(),
        &scene.materials_with_sides(p.wall_material()),
    )
    .unwrap();
    let a_min = scene.disks.iter().map(|d| d.radius()).fold(1.0, f64::min);
    let bounds = row_bounds(&scene, a_min);
    let mut deepest = 0.0f64;
    let steps = (p.t_end_ms * 1e-3 / every).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * every;
        e.run_until(t, &mut ()).unwrap();
        // The engine's own check covers disk-disk, flat-wall and wall-disk
        // contacts: nothing beyond the packing's contact gap.
        let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "at {t} s: engine check {worst:e}");
        let (d, behind) = against_rows(&scene, &e.snapshot(), &bounds);
        assert_eq!(behind, 0, "at {t} s: {behind} disks behind a row");
        deepest = deepest.max(d);
    }
    deepest
}

#[test]
fn no_disk_passes_a_row_in_the_event_driven_engine() {
    // 5 ms of the 200-disk pipe, checked every 0.25 ms, with rows of
    // polydisperse and of equal wall disks.
    for wall_w0_mm in [0.2, 0.0] {
        let p = PipeFallParams {
            t_end_ms: 5.0,
            wall_w0_mm,
            ..params()
        };
        let deepest = ed_fall(&p, 0.25e-3);
        // Hard disks: contacts at the packing's gap, round-off only.
        assert!(deepest < 1e-9, "wall_w0 {wall_w0_mm}: overlap {deepest:e}");
    }
}

#[test]
fn wall_disks_never_move_in_the_soft_sphere_engine() {
    // The soft-sphere reference on the same packing, 2 ms of fall with the
    // bottom removed and t_c = 1e-4 s (dt = 2 us, a thousand steps).
    let p = params();
    let scene = pipe_packing(&p.packing()).unwrap().scene;
    let mut e = dem::Engine::new(
        &scene,
        dem::DemParams {
            t_c: 1e-4,
            ..Default::default()
        },
    )
    .unwrap();
    e.remove_wall(scene.wall_with_role(WallRole::Bottom).unwrap())
        .unwrap();
    let bits = |e: &dem::Engine| -> Vec<u64> {
        e.wall_disk_positions()
            .iter()
            .flat_map(|q| [q.x.to_bits(), q.y.to_bits()])
            .collect()
    };
    let before = bits(&e);
    let expected: Vec<u64> = scene
        .wall_disks
        .iter()
        .flat_map(|w| [w.pos.x.to_bits(), w.pos.y.to_bits()])
        .collect();
    assert_eq!(before, expected, "the engine holds the scene's wall disks");
    let a_min = scene.disks.iter().map(|d| d.radius()).fold(1.0, f64::min);
    let bounds = row_bounds(&scene, a_min);
    for k in 1..=8 {
        e.run_until(k as f64 * 0.25e-3, &mut ()).unwrap();
        assert_eq!(
            bits(&e),
            before,
            "the wall disks moved by {} ms",
            k as f64 * 0.25
        );
        // Soft disks overlap, by up to 1.5 v t_c / pi of a contact at speed
        // v (dem/tests/wall_disks.rs): about 1e-6 m at 0.05 m/s, well
        // below the 0.1 mm a disk behind a row would be too close; the
        // bound is lowered by that much.
        let snap = e.snapshot();
        for (pos, _) in snap.pos.iter().zip(&snap.radius) {
            for &(w, bound) in &bounds {
                let d = scene.walls[w].distance(*pos);
                assert!(d > bound - 1e-5, "a disk at {pos:?} behind row {w}");
            }
        }
    }
}

/// The long dense run: the paper's 1600 polydisperse disks between
/// rough walls, 45 ms, checked every 0.5 ms (4.5 s in release).
#[test]
#[ignore]
fn long_dense_rough_fall_keeps_every_disk_in_front_of_the_rows() {
    let p = PipeFallParams {
        wall: WallKind::Rough,
        wall_w0_mm: 0.2,
        ..PipeFallParams::default()
    };
    let deepest = ed_fall(&p, 0.5e-3);
    assert!(deepest < 1e-9, "overlap {deepest:e}");
}
