//! The seed paper's pipe (docs/model.md section 5, Fig. 1 parameters): 1600
//! polydisperse disks from `scene::packing`, bottom removed at t = 0, the
//! first 5 ms, with the TC model off and on.
//! Long: `#[ignore]`d, run with
//! `cargo test -p ed --release --test pipe_fig1 -- --ignored --nocapture`.

use ed::{EdParams, Engine};
use scene::packing::{pipe_packing, PipePacking};
use scene::WallRole;
use std::time::Instant;

#[test]
#[ignore]
fn pipe_first_5ms() {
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
        e.run_until(5e-3, &mut ()).unwrap();
        let st = e.stats();
        eprintln!("t_c {t_c:e}: {:?} for 5 ms, {st:?}", start.elapsed());
        // The outflow lies 50 mm below the pile; a free fall from rest
        // covers 0.12 mm in 5 ms: nobody leaves.
        assert_eq!(e.n_active(), 1600);
        // The dense pile stays active: at least ~10 collisions per disk per
        // millisecond even with the TC model damping the rattling (the
        // paper's Fig. 1 shows most disks above 1 per ms at 5 ms).
        assert!(st.collisions() > 1600 * 10 * 5, "{st:?}");
        // No overlap beyond 1e-9 of contact: round-off is ~1e-15, a missed
        // event shows up at the scale of the relative velocity times dt.
        let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "overlap {worst:e}");
    }
}
