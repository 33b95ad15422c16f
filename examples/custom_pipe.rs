//! A pipe of one's own: a packing with other parameters than the paper's,
//! its bottom removed at t = 0, in the event-driven engine (docs/model.md
//! section 5 for the protocol; `compare run pipe-fall` runs the paper's).
//!
//! 300 disks of 1 mm mean diameter and 0.1 mm polydispersity in an 8 mm
//! pipe with smooth, weakly dissipative walls. The packing is built
//! deterministically from its seed; removing the bottom lets the pile fall
//! out through the outflow level. The centre of mass lags behind free fall
//! because the walls hold the pile back.
//!
//! ```sh
//! cargo run --release --example custom_pipe
//! ```

use scene::packing::{pipe_packing, PipePacking};
use scene::{Material, WallRole};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = PipePacking {
        n: 300,
        w0_m: 0.1e-3,
        width_m: 8e-3,
        seed: 42,
        wall_material: Material::new(0.95, 0.1, -0.5),
        ..PipePacking::default()
    };
    let packing = pipe_packing(&p)?;
    println!(
        "packing: {} disks, top {:.2} mm, bulk packing fraction {:.4}",
        packing.scene.disks.len(),
        packing.top_m * 1e3,
        packing.bulk_fraction.unwrap_or(f64::NAN)
    );
    // t = 0: the bottom goes.
    let mut scene = packing.scene.clone();
    let bottom = scene
        .wall_with_role(WallRole::Bottom)
        .ok_or("the packing has a bottom")?;
    scene.walls.remove(bottom);

    let mut engine = ed::Engine::new(&scene, ed::EdParams::default())?;
    let mut rec = ed::Recorder::default();
    let y0 = centre_of_mass_y(&engine.snapshot());
    println!("  t (ms)   fall of the centre of mass (mm)   free fall (mm)   disks left");
    for k in 1..=5 {
        let t = 2e-3 * k as f64;
        engine.run_until(t, &mut rec)?;
        let s = engine.snapshot();
        println!(
            "{:8.1} {:34.4} {:16.4} {:12}",
            t * 1e3,
            (y0 - centre_of_mass_y(&s)) * 1e3,
            0.5 * 9.81 * t * t * 1e3,
            rec.exits.len()
        );
    }
    println!(
        "{} collisions ({} with the walls)",
        rec.collisions.len(),
        engine.stats().wall_collisions
    );
    Ok(())
}

/// The mass-weighted mean height of the disks still in the pipe, m.
fn centre_of_mass_y(s: &scene::Snapshot) -> f64 {
    let m: f64 = s.mass.iter().sum();
    s.mass.iter().zip(&s.pos).map(|(m, p)| m * p.y).sum::<f64>() / m
}
