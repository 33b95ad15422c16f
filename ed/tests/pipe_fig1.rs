//! The seed paper's pipe (physics.md section 5, Fig. 1 parameters): 1600
//! polydisperse disks from `scene::packing`, bottom removed at t = 0.
//! Long: `#[ignore]`d, run with `cargo test -p ed --release -- --ignored`.

use ed::{EdParams, Engine};
use scene::packing::{pipe_packing, PipePacking};
use scene::WallRole;
use std::time::Instant;

#[test]
#[ignore]
fn pipe_first_5ms_probe() {
    let packing = pipe_packing(&PipePacking::default()).unwrap();
    let scene = packing.scene;
    let bottom = scene.wall_with_role(WallRole::Bottom).unwrap();
    for t_c in [0.0, 1e-6, 1e-5] {
        let mut e = Engine::new(
            &scene,
            EdParams {
                t_c,
                ..EdParams::default()
            },
        )
        .unwrap();
        e.remove_wall(bottom).unwrap();
        let start = Instant::now();
        let r = e.run_until(5e-3, &mut ());
        eprintln!(
            "t_c {t_c:e}: {:?} in {:?}: t = {:e}, {:?}",
            r.err().map(|x| x.to_string()),
            start.elapsed(),
            e.time(),
            e.stats()
        );
    }
}
