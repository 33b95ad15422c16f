//! An elastic smooth gas (eps = 1, beta0 = -1) of 1000 disks at packing
//! fraction 0.5, periodic both ways, no gravity: the engine must conserve
//! energy and momentum and never let disks overlap.

mod common;

use ed::{EdParams, Engine, Neighbours, QueueKind};

fn run_gas(queue: QueueKind, neighbours: Neighbours) {
    let scene = common::gas(40, 25, 0.5, 7);
    let params = EdParams {
        queue,
        neighbours,
        ..EdParams::default()
    };
    let mut e = Engine::new(&scene, params).unwrap();
    let s0 = e.snapshot();
    let (e0, p0) = (common::energy(&s0), common::momentum(&s0));
    // Momentum scale: sum of |m v|, to make the momentum bound relative.
    let p_scale: f64 = (0..s0.len()).map(|k| s0.mass[k] * s0.vel[k].length()).sum();
    let mut next_check = 100_000;
    while e.stats().pair_collisions < 1_000_000 {
        e.step(&mut ())
            .unwrap()
            .expect("a gas never runs out of events");
        if e.stats().pair_collisions >= next_check {
            next_check += 100_000;
            let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
            // 1e-9 of a diameter (the acceptance bound): contacts are found
            // to round-off (~1e-15), so anything near 1e-9 is a missed event.
            assert!(
                worst < 1e-9,
                "overlap {worst:e} of contact at t = {}",
                e.time()
            );
            let s = e.snapshot();
            let de = (common::energy(&s) - e0).abs() / e0;
            // 1e-10 relative (acceptance bound): each elastic collision
            // conserves energy to ~1e-16, a random walk over 1e6 gives ~1e-13.
            assert!(de < 1e-10, "energy drift {de:e} at t = {}", e.time());
            let dp = (common::momentum(&s) - p0).length() / p_scale;
            // Same reasoning as energy: round-off per collision ~1e-16.
            assert!(dp < 1e-12, "momentum drift {dp:e} at t = {}", e.time());
        }
    }
    let st = e.stats();
    assert_eq!(st.wall_collisions, 0);
    assert_eq!(st.exits, 0);
    // A gas at phi = 0.5 crosses cells about half as often as it collides
    // (0.45 per collision) and leaves shells of 0.1 diameter about as
    // often; the bookkeeping events must be substantial (this guards the
    // stats themselves), and of the one kind the search uses.
    match neighbours {
        Neighbours::CellList | Neighbours::Auto => {
            assert!(st.cell_crossings > 100_000 && st.shell_exits == 0, "{st:?}")
        }
        Neighbours::List { .. } => {
            assert!(st.shell_exits > 100_000 && st.cell_crossings == 0, "{st:?}")
        }
    }
    // Auto stands for the cell list at phi = 0.5 (below Neighbours::AUTO_PHI).
    if neighbours == Neighbours::Auto {
        assert_eq!(e.neighbours(), Neighbours::CellList);
    }
    eprintln!("{queue:?}, {neighbours:?}: {st:?}, t = {}", e.time());
}

#[test]
fn elastic_gas_conserves_energy_momentum_no_overlap() {
    run_gas(QueueKind::Tournament, Neighbours::default());
}

#[test]
fn elastic_gas_with_neighbour_lists() {
    run_gas(QueueKind::Tournament, Neighbours::List { shell: 0.2 });
}

#[test]
fn elastic_gas_with_the_cell_list() {
    run_gas(QueueKind::Tournament, Neighbours::CellList);
}

#[test]
fn elastic_gas_on_the_reference_heap() {
    run_gas(QueueKind::BinaryHeap, Neighbours::List { shell: 0.1 });
}
