//! The fast pipe-fall check (issue "the falling pipe", "Must be shown"):
//! 200 disks for 5 ms with the paper's Fig. 1 materials and the TC model.
//! The run must keep the disks apart, close the energy balance
//! `E_kin + E_pot + E_diss = E(0)` to round-off, and write outputs that
//! parse and carry every parameter.

use compare::output::read_csv;
use compare::scenario::pipe_fall::{run, PipeFallParams};
use std::path::Path;

fn params() -> PipeFallParams {
    PipeFallParams {
        n: 200,
        t_end_ms: 5.0,
        seed: 7,
        ..PipeFallParams::default()
    }
}

const CSVS: [&str; 10] = [
    "energy.csv",
    "centre.csv",
    "velocity.csv",
    "packing.csv",
    "cracks.csv",
    "crack_tracks.csv",
    "spin.csv",
    "snapshots.csv",
    "summary.csv",
    "energy.csv",
];

fn png_size(path: &Path) -> (u32, u32) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let r = png::Decoder::new(file).read_info().unwrap();
    (r.info().width, r.info().height)
}

#[test]
fn two_hundred_disks_for_five_ms() {
    let dir = tempfile::tempdir().unwrap();
    let p = params();
    let r = run(&p, dir.path(), &()).unwrap();

    // Nobody leaves in 5 ms (the outflow is 50 mm down), so the balance is
    // on all disks.
    assert_eq!(r.exits, 0);
    // No overlaps: the engine's check at every sample found none deeper
    // than round-off. 1e-9 relative is the packing's own contact gap, far
    // above the round-off of a pair at contact (~1e-15) and far below the
    // depth at which the run itself stops as broken (OVERLAP_BUG_REL).
    assert!(r.max_overlap_rel < 1e-9, "overlap {:e}", r.max_overlap_rel);
    // Energy balance to 1e-9 of the total (the bound). The total is
    // mostly potential energy (about 100 times the kinetic energy), so check
    // it also against the energy that moves: kinetic at start plus
    // dissipated. Each collision's energy change is exact to round-off
    // (~1e-16 of the pair's energy) and there are a few thousand of them.
    assert!(r.max_balance_rel < 1e-9, "balance {:e}", r.max_balance_rel);
    assert!(
        r.max_balance_abs < 1e-9 * (r.e_kin0 + r.e_diss),
        "balance {:e} J/m against {:e} J/m moved",
        r.max_balance_abs,
        r.e_kin0 + r.e_diss
    );
    // Dissipation is on: the run lost energy (eps = 0.98 and friction).
    assert!(r.e_diss > 0.0);
    assert!(r.collisions > 200, "collisions {}", r.collisions);

    // Every output parses and carries the parameters.
    let dir = dir.path();
    let toml = std::fs::read_to_string(dir.join("params.toml")).unwrap();
    assert_eq!(PipeFallParams::from_toml(&toml).unwrap(), p);
    for name in CSVS {
        let t = read_csv(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(PipeFallParams::from_toml(&t.params).unwrap(), p, "{name}");
        assert!(!t.header.is_empty(), "{name}");
        for row in &t.rows {
            assert_eq!(row.len(), t.header.len(), "{name}");
        }
    }
    // Samples every 0.5 ms from 0 to 5 ms plus the panels at (2k+1) 5/9 ms:
    // 11 + 4 (5 ms is both) = 15 rows.
    let e = read_csv(&dir.join("energy.csv")).unwrap();
    let t = e.numbers("t_ms").unwrap();
    assert_eq!(t.len(), 15);
    assert_eq!(t[0], 0.0);
    assert_eq!(*t.last().unwrap(), 5.0);
    for name in [
        "e_trans_J_m",
        "e_rot_J_m",
        "e_pot_J_m",
        "e_diss_J_m",
        "balance_rel",
    ] {
        assert!(
            e.numbers(name).unwrap().iter().all(|x| x.is_finite()),
            "{name}"
        );
    }
    let diss = e.numbers("e_diss_J_m").unwrap();
    assert!(
        diss.windows(2).all(|w| w[1] >= w[0]),
        "dissipation never decreases"
    );
    // Panel snapshots: 5 panels of 200 disks.
    let s = read_csv(&dir.join("snapshots.csv")).unwrap();
    assert_eq!(s.rows.len(), 5 * 200);
    // The summary has one row and the same parameters.
    let sum = read_csv(&dir.join("summary.csv")).unwrap();
    assert_eq!(sum.rows.len(), 1);
    assert_eq!(sum.numbers("collisions").unwrap()[0], r.collisions as f64);
    // Figures decode: five panels of 20.2 mm at 6 px/mm side by side.
    let (w, h) = png_size(&dir.join("fig1.png"));
    assert!(w >= 5 * 121 && h > 100, "{w} x {h}");
    let (w, h) = png_size(&dir.join("packing.png"));
    assert!(w > 200 && h > 50, "{w} x {h}");
}

#[test]
fn runs_are_reproducible() {
    // Same parameters, same results: everything is seeded.
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let p = PipeFallParams {
        t_end_ms: 1.0,
        ..params()
    };
    let ra = run(&p, a.path(), &()).unwrap();
    let rb = run(&p, b.path(), &()).unwrap();
    assert_eq!(ra.events, rb.events);
    for name in ["energy.csv", "snapshots.csv", "summary.csv"] {
        let x = std::fs::read_to_string(a.path().join(name)).unwrap();
        let y = std::fs::read_to_string(b.path().join(name)).unwrap();
        assert!(x == y, "{name} differs between identical runs");
    }
}
