//! Bad parameters, bad scenes and bad calls are errors that name the key or
//! index, the value and the allowed range (never panics). Each case carries
//! its exact message.

use dem::{DemError, DemMode, DemParams, Engine};
use scene::{Disk, Material, Periodic, Rect, Scene, Vec2, Wall};

fn scene() -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.01, 0.01)));
    s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    s.add_disk(Disk::with_density(Vec2::new(0.005, 0.001), 0.5e-3, 2500.0));
    s
}

fn err(scene: &Scene, p: DemParams) -> String {
    match Engine::new(scene, p) {
        Ok(_) => panic!("expected an error for {p:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_parameters_name_key_value_and_range() {
    let s = scene();
    let cases: Vec<(DemParams, &str)> = vec![
        (
            DemParams { t_c: 0.0, ..Default::default() },
            "DEM parameter t_c = 0 is out of range, expected a finite contact duration t_c > 0 s",
        ),
        (
            DemParams { t_c: -1e-5, ..Default::default() },
            "DEM parameter t_c = -0.00001 is out of range, expected a finite contact duration t_c > 0 s",
        ),
        (
            DemParams { t_c: f64::NAN, ..Default::default() },
            "DEM parameter t_c = NaN is out of range, expected a finite contact duration t_c > 0 s",
        ),
        (
            DemParams { dt_fraction: 1.0, ..Default::default() },
            "DEM parameter dt_fraction = 1 is out of range, expected dt_fraction >= 10 (dt = t_c / dt_fraction must be well below t_c for the explicit integrator)",
        ),
        (
            DemParams { dt_fraction: f64::INFINITY, ..Default::default() },
            "DEM parameter dt_fraction = inf is out of range, expected dt_fraction >= 10 (dt = t_c / dt_fraction must be well below t_c for the explicit integrator)",
        ),
        (
            DemParams { skin_fraction: -0.1, ..Default::default() },
            "DEM parameter skin_fraction = -0.1 is out of range, expected 0 <= skin_fraction <= 1 (in units of the smallest disk radius)",
        ),
        (
            DemParams { native_frequency_dt: 0.0, ..Default::default() },
            "DEM parameter native_frequency_dt = 0 is out of range, expected 0 < native_frequency_dt <= 10",
        ),
        (
            DemParams { native_damping_ratio: 1e3, ..Default::default() },
            "DEM parameter native_damping_ratio = 1000 is out of range, expected 0 < native_damping_ratio <= 100",
        ),
    ];
    for (p, msg) in cases {
        assert_eq!(err(&s, p), msg);
    }
}

#[test]
fn materials_the_law_cannot_use() {
    let mut s = scene();
    s.material = Material::new(0.0, 0.5, 0.5);
    assert_eq!(
        err(&s, DemParams::default()),
        "disk-disk material: eps = 0 cannot be used by the spring-dashpot contact law, expected 0 < eps <= 1 (eps = 0 needs an infinite dashpot)"
    );
    let mut s = scene();
    s.walls[0].material = Material::new(0.0, 0.5, 0.5);
    assert_eq!(
        err(&s, DemParams::default()),
        "wall 'bottom': eps = 0 cannot be used by the spring-dashpot contact law, expected 0 < eps <= 1 (eps = 0 needs an infinite dashpot)"
    );
}

#[test]
fn invalid_scenes_are_refused() {
    let mut s = scene();
    s.disks[0].pos.y = 0.0001;
    let e = Engine::new(&s, DemParams::default())
        .err()
        .expect("disk crosses the floor");
    assert!(matches!(e, DemError::Scene(_)));
    assert!(
        e.to_string()
            .starts_with("invalid scene: disk 0 crosses wall 'bottom'"),
        "{e}"
    );
}

#[test]
fn bad_calls() {
    for mode in [DemMode::SpringDashpot, DemMode::RapierNative] {
        let p = DemParams {
            mode,
            ..Default::default()
        };
        let mut e = Engine::new(&scene(), p).expect("valid");
        assert_eq!(
            e.remove_wall(3).unwrap_err().to_string(),
            "wall 3 does not exist or was removed, expected one of the scene's 1 walls still present"
        );
        e.remove_wall(0).expect("the bottom exists");
        assert_eq!(
            e.remove_wall(0).unwrap_err().to_string(),
            "wall 0 does not exist or was removed, expected one of the scene's 1 walls still present"
        );
        assert_eq!(
            e.set_materials(Material::default(), &[])
                .unwrap_err()
                .to_string(),
            "0 wall materials given, expected 1 (one per wall of the scene, in scene order)"
        );
        assert_eq!(
            e.set_materials(Material::new(0.9, -1.0, 0.5), &[Material::FIG1_WALL]).unwrap_err().to_string(),
            "disk-disk material: mu = -1 cannot be used by the spring-dashpot contact law, expected a finite mu >= 0"
        );
        assert_eq!(
            e.run_until(f64::NAN, &mut ()).unwrap_err().to_string(),
            "DEM parameter run_until time = NaN is out of range, expected a finite time, s"
        );
    }
}

#[test]
fn rapier_native_refuses_periodic_scenes() {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.01, 0.01)));
    s.periodic = Periodic { x: true, y: false };
    s.add_disk(Disk::with_density(Vec2::new(0.005, 0.005), 0.5e-3, 2500.0));
    let p = DemParams {
        mode: DemMode::RapierNative,
        ..Default::default()
    };
    assert_eq!(
        err(&s, p),
        "the rapier-native mode does not support periodic boundaries, expected a scene without it"
    );
}

#[test]
fn parameter_files_reject_unknown_keys_and_default_the_rest() {
    let p: DemParams =
        serde_json::from_str(r#"{"t_c": 2e-5, "mode": "RapierNative"}"#).expect("known keys");
    assert_eq!(p.t_c, 2e-5);
    assert_eq!(p.mode, DemMode::RapierNative);
    assert_eq!(p.dt_fraction, 50.0);
    let e = serde_json::from_str::<DemParams>(r#"{"tc": 2e-5}"#)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("unknown field `tc`"), "{e}");
}
