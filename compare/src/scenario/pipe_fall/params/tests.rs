//! The pipe-fall parameters: defaults, round trips, every key, the
//! refused combinations.

use super::*;
use crate::params::{apply_all, split_assignment};
use scene::packing::{PHI0_MAX, PHI0_MIN};

#[test]
fn defaults_are_the_papers_fig1_run() {
    let p = PipeFallParams::default();
    assert_eq!(
        (p.n, p.d0_mm, p.w0_mm, p.width_mm, p.v_rms_m_s),
        (1600, 1.0, 0.2, 20.2, 0.03)
    );
    assert_eq!(
        (p.eps, p.eps_w, p.mu, p.mu_w, p.beta0, p.beta0_w),
        (0.98, 0.99, 0.5, 10.0, 0.5, 0.5)
    );
    assert_eq!(p.t_end_ms, 45.0);
    let t = p.panel_times_ms();
    for (a, b) in t.iter().zip([5.0, 15.0, 25.0, 35.0, 45.0]) {
        assert!((a - b).abs() < 1e-12, "{t:?}");
    }
    p.validate().unwrap();
}

#[test]
fn toml_round_trip() {
    let p = PipeFallParams {
        grey: GreyScale::Linear,
        queue: ed::QueueKind::BinaryHeap,
        seed: crate::params::SEED_MAX,
        ..PipeFallParams::default()
    };
    let text = p.to_toml().unwrap();
    assert!(text.contains("grey = \"linear\""), "{text}");
    assert_eq!(PipeFallParams::from_toml(&text).unwrap(), p);
    assert!(PipeFallParams::from_toml(&format!("{text}\nfoo = 1\n")).is_err());
}

#[test]
fn every_key_sets_its_field() {
    let sets = [
        "n=10",
        "d0=2",
        "w0=0.1",
        "width=30",
        "v_rms=0.06",
        "seed=9",
        "eps=0.9",
        "eps_w=0.95",
        "mu=0.2",
        "mu_w=1",
        "beta0=-0.5",
        "beta0_w=0",
        "t_end=15",
        "t_c=1e-5",
        "sample=0.25",
        "window=2",
        "grey=linear",
        "px_per_mm=4",
        "slice=0.5",
        "column=1",
        "crack_gap=0.1",
        "crack_layers=3",
        "spin_tol=0.1",
        "queue=binary_heap",
        "wall=rough",
        "wall_d=1.2",
        "wall_spacing=0.9",
        "wall_w0=0.1",
        "wall_recess=0.05",
        "wall_seed=4",
        "phi0=0.7",
        "search=cells",
        "prep=geometric",
        "prep_window=20",
        "prep_rescale=0.5",
        "prep_max=100",
        "engine=dem",
        "dem_t_c=1e-6",
        "dem_dt_fraction=100",
    ];
    let table = table();
    assert_eq!(sets.len(), table.len(), "one example per key");
    let s: Vec<_> = sets.iter().map(|a| split_assignment(a).unwrap()).collect();
    let mut p = PipeFallParams::default();
    apply_all(&table, "pipe-fall", &mut p, &s).unwrap();
    let expect = PipeFallParams {
        n: 10,
        d0_mm: 2.0,
        w0_mm: 0.1,
        width_mm: 30.0,
        v_rms_m_s: 0.06,
        seed: 9,
        eps: 0.9,
        eps_w: 0.95,
        mu: 0.2,
        mu_w: 1.0,
        beta0: -0.5,
        beta0_w: 0.0,
        t_end_ms: 15.0,
        t_c_s: 1e-5,
        sample_ms: 0.25,
        window_ms: 2.0,
        grey: GreyScale::Linear,
        px_per_mm: 4.0,
        slice_mm: 0.5,
        column_mm: 1.0,
        crack_gap_mm: 0.1,
        crack_layers: 3,
        spin_tol: 0.1,
        queue: ed::QueueKind::BinaryHeap,
        wall: WallKind::Rough,
        wall_d_mm: 1.2,
        wall_spacing_mm: 0.9,
        wall_w0_mm: 0.1,
        wall_recess_mm: 0.05,
        wall_seed: 4,
        phi0: 0.7,
        search: Search::Cells,
        prep: Prep::Geometric,
        prep_window_ms: 20.0,
        prep_rescale_ms: 0.5,
        prep_max_ms: 100.0,
        engine: EngineKind::Dem,
        dem_t_c_s: 1e-6,
        dem_dt_fraction: 100.0,
    };
    assert_eq!(p, expect);
    p.validate().unwrap();
}

#[test]
fn inconsistent_combinations_are_refused() {
    let bad = |f: fn(&mut PipeFallParams)| {
        let mut p = PipeFallParams::default();
        f(&mut p);
        let e = p.validate().unwrap_err();
        assert_eq!(e.exit_code(), 2);
        e.to_string()
    };
    assert!(bad(|p| p.w0_mm = 0.5).contains("w0 = 0.5 mm must be below d0 / 2"));
    assert!(bad(|p| p.width_mm = 1.0).contains("width = 1 mm must be at least"));
    assert!(bad(|p| p.sample_ms = 50.0).contains("sample = 50 ms must not exceed t_end = 45 ms"));
    assert_eq!(
            bad(|p| p.phi0 = 0.1),
            format!("inconsistent parameters: phi0 = 0.1 must be 0 (the relaxed pile) or in [{PHI0_MIN}, {PHI0_MAX}]")
        );
    let rough = |f: fn(&mut PipeFallParams)| {
        let mut p = PipeFallParams {
            wall: WallKind::Rough,
            ..PipeFallParams::default()
        };
        f(&mut p);
        let e = p.validate().unwrap_err();
        assert_eq!(e.exit_code(), 2);
        e.to_string()
    };
    assert!(rough(|p| p.wall_w0_mm = 0.5)
        .contains("wall_w0 = 0.5 mm must be below wall_d / 2 = 0.5 mm"));
    assert!(rough(|p| p.wall_recess_mm = 0.5)
        .contains("wall_recess = 0.5 mm must be below the smallest wall-disk radius"));
    assert!(rough(|p| p.wall_spacing_mm = 200.0)
        .contains("wall_spacing = 200 mm must be at most 100 wall_d = 100 mm"));
    assert!(rough(|p| p.width_mm = 2.0).contains(
        "width = 2 mm must be at least the largest diameter plus what the wall disks take"
    ));
    // Flat walls ignore the wall-disk keys.
    let mut p = PipeFallParams {
        wall_w0_mm: 0.5,
        ..PipeFallParams::default()
    };
    p.validate().unwrap();
    p.wall = WallKind::Rough;
    assert!(p.validate().is_err());
}

#[test]
fn rough_walls_and_phi0_reach_the_packing() {
    let p = PipeFallParams {
        wall: WallKind::Rough,
        wall_d_mm: 1.2,
        wall_spacing_mm: 0.9,
        wall_w0_mm: 0.1,
        wall_recess_mm: 0.05,
        wall_seed: 4,
        phi0: 0.7,
        ..PipeFallParams::default()
    };
    let k = p.packing();
    assert_eq!(
        k.rough,
        Some(RoughWall {
            diameter_m: 1.2e-3,
            spacing_m: 0.9 * 1e-3,
            w_m: 0.1e-3,
            recess_m: 0.05e-3,
            seed: 4,
        })
    );
    assert_eq!(k.phi0, Some(0.7));
    // The defaults: flat walls, the relaxed pile.
    let d = PipeFallParams::default().packing();
    assert_eq!((d.rough, d.phi0), (None, None));
    // A params.toml written before the wall keys existed still reads,
    // with the defaults.
    let old = PipeFallParams::default().to_toml().unwrap();
    let old: String = old
        .lines()
        .filter(|l| {
            !l.starts_with("wall")
                && !l.starts_with("phi0")
                && !l.starts_with("prep")
                && !l.starts_with("engine")
                && !l.starts_with("dem_")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(
        PipeFallParams::from_toml(&old).unwrap(),
        PipeFallParams::default()
    );
    let text = p.to_toml().unwrap();
    assert!(text.contains("wall = \"rough\""), "{text}");
    assert_eq!(PipeFallParams::from_toml(&text).unwrap(), p);
}
