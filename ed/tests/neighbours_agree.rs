//! The two neighbour searches (the cell list and neighbour lists with a
//! shell) must find the same collisions. They compute a pair's contact
//! time at different moments (a cell crossing, a shell exit, a partner's
//! collision), so the times differ by round-off, which the dynamics (a
//! dense, chaotic box) then amplifies; for the first thousands of
//! collisions the same pairs collide in the same order at the same times
//! to far better than any physical tolerance. Any missed contact would
//! break the sequence at once.

mod common;

use ed::{EdParams, Engine, Neighbours, Recorder};
use scene::Scene;

/// The first `n` collisions of `scene` with `neighbours`.
fn collisions(
    scene: &Scene,
    params: EdParams,
    neighbours: Neighbours,
    n: usize,
) -> (Recorder, Engine) {
    let mut e = Engine::new(
        scene,
        EdParams {
            neighbours,
            ..params
        },
    )
    .unwrap();
    let mut rec = Recorder::default();
    while rec.collisions.len() < n {
        e.step(&mut rec).unwrap().expect("the box keeps colliding");
    }
    (rec, e)
}

#[test]
fn lists_and_cells_find_the_same_collisions_in_a_box_with_gravity() {
    let scene = common::pipe_box(12, 20, 5);
    // TC on, so the dissipative box cannot collapse in these collisions.
    let params = EdParams {
        t_c: 1e-5,
        ..EdParams::default()
    };
    // About 17 collisions per disk: before chaos has amplified the
    // round-off differences to the scale of the order of events (measured:
    // the first pair swap comes after about 11 500 collisions).
    let n = 4_000;
    let (cells, ec) = collisions(&scene, params, Neighbours::CellList, n);
    for shell in [0.05, 0.2, 1.0] {
        let (lists, el) = collisions(&scene, params, Neighbours::List { shell }, n);
        let mut worst = 0.0f64;
        for (k, (a, b)) in cells.collisions[..n]
            .iter()
            .zip(&lists.collisions[..n])
            .enumerate()
        {
            let pair = |c: &scene::CollisionRecord| match c.partner {
                scene::Partner::Disk(j) => (c.i.min(j), c.i.max(j), true),
                scene::Partner::Wall(w) => (c.i, w, false),
            };
            assert!(
                pair(a) == pair(b),
                "collision {k} differs (shell {shell}): cells {a:?}, lists {b:?}"
            );
            worst = worst.max((a.time - b.time).abs() / a.time);
        }
        // Round-off (1e-16) amplified by the chaos of 17 collisions per
        // disk: measured 3e-10 at 4000 collisions with shell 0.05; 1e-8
        // leaves a factor 30, and a missed or spurious contact would
        // show as a different pair, not as a time.
        assert!(worst < 1e-8, "shell {shell}: times differ by {worst:e}");
        assert!(el.stats().shell_exits > 0 && el.stats().cell_crossings == 0);
        assert!(el.check().is_empty(), "overlaps with shell {shell}");
        eprintln!(
            "shell {shell}: {:?}, worst time difference {worst:e}",
            el.stats()
        );
    }
    assert!(ec.stats().wall_collisions > 0, "the walls must take part");
}

#[test]
fn auto_takes_lists_for_the_pipe_packing_and_cells_for_the_gas() {
    let pipe = scene::packing::pipe_packing(&scene::packing::PipePacking::default()).unwrap();
    let e = Engine::new(&pipe.scene, EdParams::default()).unwrap();
    assert_eq!(
        e.neighbours(),
        Neighbours::List {
            shell: Neighbours::DEFAULT_SHELL
        }
    );
    let e = Engine::new(&common::gas(20, 20, 0.5, 1), EdParams::default()).unwrap();
    assert_eq!(e.neighbours(), Neighbours::CellList);
    let e = Engine::new(&common::gas(20, 20, 0.7, 1), EdParams::default()).unwrap();
    assert_eq!(e.neighbours(), Neighbours::CellList);
}

#[test]
fn a_bad_shell_is_refused() {
    for shell in [0.0, -0.1, 1.5, f64::NAN] {
        let err = Engine::new(
            &common::gas(4, 4, 0.5, 1),
            EdParams {
                neighbours: Neighbours::List { shell },
                ..EdParams::default()
            },
        )
        .unwrap_err();
        assert!(err.to_string().contains("neighbours.list.shell"), "{err}");
    }
}

#[test]
fn very_unequal_radii_refuse_lists_and_auto_takes_the_cell_list() {
    // Two disks of radius 1 and one of 0.01, open box: the bounding box is
    // packed to 0.785, above Neighbours::AUTO_PHI, but the list capacity
    // bound ((2 + 0.85 + 0.01) / 0.01)^2 is far above the 1023 accepted.
    let mut s = scene::Scene::new(scene::Rect::new(
        scene::Vec2::ZERO,
        scene::Vec2::new(4.1, 2.1),
    ));
    s.gravity = scene::Vec2::ZERO;
    for (x, y, a) in [(1.0, 1.0, 1.0), (3.001, 1.0, 1.0), (2.0, 1.9, 0.01)] {
        s.add_disk(scene::Disk::new(scene::Vec2::new(x, y), a, 1.0));
    }
    let lists = EdParams {
        neighbours: Neighbours::List { shell: 0.2 },
        ..EdParams::default()
    };
    let err = Engine::new(&s, lists).unwrap_err();
    assert!(err.to_string().contains("entries per disk"), "{err}");
    let e = Engine::new(&s, EdParams::default()).unwrap();
    assert_eq!(e.neighbours(), Neighbours::CellList);
}
