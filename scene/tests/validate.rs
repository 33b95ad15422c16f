//! Each way a scene can be ill-posed gives an error that names the particle
//! or wall and the value (issue: "Validating a scene").

use scene::{Disk, Material, Periodic, Rect, Scene, SceneError, Vec2, Wall, WallDisk};

const A: f64 = 0.5e-3; // disk radius, m
const M: f64 = 1e-3; // disk mass, kg

/// A 10 mm x 10 mm box with side walls and a floor, two disks well apart.
fn good() -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(10e-3, 10e-3)));
    s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    s.add_wall(Wall::vertical("right", 10e-3, false, Material::FIG1_WALL));
    s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    s.add_disk(Disk::new(Vec2::new(2e-3, 2e-3), A, M));
    s.add_disk(Disk::new(Vec2::new(5e-3, 2e-3), A, M));
    s
}

fn err(s: &Scene) -> (SceneError, String) {
    let e = s.validate().expect_err("scene should be invalid");
    let msg = e.to_string();
    (e, msg)
}

#[test]
fn the_good_scene_validates() {
    good().validate().unwrap();
}

#[test]
fn touching_disks_are_not_an_overlap() {
    let mut s = good();
    s.disks[1].pos = s.disks[0].pos + Vec2::new(2.0 * A, 0.0);
    s.validate().unwrap();
}

#[test]
fn overlapping_disks() {
    let mut s = good();
    s.disks[1].pos = s.disks[0].pos + Vec2::new(0.9e-3, 0.0);
    let (e, msg) = err(&s);
    assert!(matches!(e, SceneError::Overlap { i: 0, j: 1, .. }), "{e:?}");
    assert_eq!(
        msg,
        "disks 0 and 1 overlap by 1.000e-4 m (centres 9.000000e-4 m apart, radii sum 1.000000e-3 m), expected no overlap"
    );
}

#[test]
fn overlap_across_a_periodic_boundary_is_found() {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(10e-3, 10e-3)));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    s.add_disk(Disk::new(Vec2::new(0.2e-3, 5e-3), A, M));
    s.add_disk(Disk::new(Vec2::new(9.9e-3, 5e-3), A, M));
    let (e, _) = err(&s);
    assert!(matches!(e, SceneError::Overlap { i: 0, j: 1, .. }), "{e:?}");
}

#[test]
fn disk_outside_a_wall() {
    let mut s = good();
    s.disks[0].pos.x = 0.3e-3;
    let (e, msg) = err(&s);
    assert!(
        matches!(e, SceneError::OutsideWall { disk: 0, .. }),
        "{e:?}"
    );
    assert_eq!(
        msg,
        "disk 0 crosses wall 'left' by 2.000e-4 m (centre 3.000000e-4 m from the wall, radius 5.000000e-4 m), expected it inside the walls"
    );
}

#[test]
fn restitution_out_of_range() {
    let mut s = good();
    s.material.eps = 1.2;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "disk-disk material: eps = 1.2 is out of range, expected 0 <= eps <= 1"
    );
    let mut s = good();
    s.walls[1].material.eps = -0.1;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "wall 'right': eps = -0.1 is out of range, expected 0 <= eps <= 1"
    );
}

#[test]
fn negative_friction() {
    let mut s = good();
    s.material.mu = -0.5;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "disk-disk material: mu = -0.5 is out of range, expected a finite mu >= 0"
    );
}

#[test]
fn tangential_restitution_out_of_range() {
    let mut s = good();
    s.walls[2].material.beta0 = 1.5;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "wall 'bottom': beta0 = 1.5 is out of range, expected -1 <= beta0 <= 1"
    );
}

#[test]
fn radius_not_positive() {
    let mut s = good();
    s.disks[1].ball.radius = 0.0;
    let (_, msg) = err(&s);
    assert_eq!(msg, "disk 1 has radius 0 m, expected a positive radius");
}

#[test]
fn mass_not_positive() {
    let mut s = good();
    s.disks[0].mass = -1.0;
    let (_, msg) = err(&s);
    assert_eq!(msg, "disk 0 has mass -1 kg, expected a positive mass");
}

#[test]
fn non_finite_numbers() {
    let mut s = good();
    s.disks[1].vel.y = f64::NAN;
    let (_, msg) = err(&s);
    assert_eq!(msg, "disk 1 velocity y is NaN, expected a finite number");

    let mut s = good();
    s.disks[0].spin = f64::INFINITY;
    let (_, msg) = err(&s);
    assert_eq!(msg, "disk 0 spin is inf, expected a finite number");

    let mut s = good();
    s.material.mu = f64::NAN;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "disk-disk material mu is NaN, expected a finite number"
    );

    let mut s = good();
    s.gravity.y = f64::NEG_INFINITY;
    let (_, msg) = err(&s);
    assert_eq!(msg, "gravity y is -inf, expected a finite number");
}

#[test]
fn wall_across_a_periodic_direction() {
    let mut s = good();
    s.periodic.x = true;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "wall 'left' cuts the periodic x direction, expected walls only along non-periodic directions"
    );
}

#[test]
fn periodic_cell_too_short() {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(1.5e-3, 10e-3)));
    s.periodic.x = true;
    s.add_disk(Disk::new(Vec2::new(0.7e-3, 5e-3), A, M));
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "periodic x length 0.0015 m is less than two largest diameters (0.002 m), expected a longer periodic cell"
    );
}

#[test]
fn degenerate_domain() {
    let s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.0, 1.0)));
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "domain is 0 m x 1 m, expected positive width and height"
    );
}

#[test]
fn overlap_check_scales_to_many_disks() {
    // 100 x 100 disks on a square lattice of spacing 2.5 a: valid; then one
    // pair pushed together is found among 10^4 disks.
    let n = 100;
    let sp = 2.5 * A;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::splat(n as f64 * sp)));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    for i in 0..n {
        for j in 0..n {
            s.add_disk(Disk::new(
                Vec2::new((i as f64 + 0.5) * sp, (j as f64 + 0.5) * sp),
                A,
                M,
            ));
        }
    }
    s.validate().unwrap();
    let k = 57 * n + 42;
    s.disks[k].pos.x += 0.7 * A; // now 1.8 a from its right neighbour
    let (e, _) = err(&s);
    assert!(
        matches!(e, SceneError::Overlap { i, j, .. } if i == k && j == k + n),
        "{e:?}"
    );
}

/// The good scene with a rough left wall: wall disks of radius `A` centred
/// on the wall line, one diameter apart.
fn rough() -> Scene {
    let mut s = good();
    for k in 0..10 {
        let y = (2 * k + 1) as f64 * A;
        s.add_wall_disk(WallDisk::new(Vec2::new(0.0, y), A, 0));
    }
    s
}

#[test]
fn a_rough_wall_validates_and_its_disks_may_touch_each_other() {
    let s = rough();
    s.validate().unwrap();
    // Neighbouring wall disks touch (centres 2A apart): not an error.
    let d = s.wall_disks[1].pos - s.wall_disks[0].pos;
    assert_eq!(d.length(), 2.0 * A);
}

#[test]
fn disk_overlapping_a_wall_disk() {
    let mut s = rough();
    // Disk 0 put 1.5 A from wall disk 1's centre: 0.5 A of overlap.
    s.disks[0].pos = s.wall_disks[1].pos + Vec2::new(1.5 * A, 0.0);
    let (e, msg) = err(&s);
    assert!(
        matches!(
            e,
            SceneError::OverlapWallDisk {
                disk: 0,
                wall_disk: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        msg,
        "disk 0 overlaps wall disk 1 by 2.500e-4 m (centres 7.500000e-4 m apart, radii sum 1.000000e-3 m), expected no overlap"
    );
}

#[test]
fn wall_disk_naming_a_missing_wall() {
    let mut s = rough();
    s.wall_disks[3].wall = 7;
    let (e, msg) = err(&s);
    assert!(
        matches!(e, SceneError::WallDiskWall { wall_disk: 3, .. }),
        "{e:?}"
    );
    assert_eq!(
        msg,
        "wall disk 3 lines wall 7, but the scene has 3 walls, expected an index below 3"
    );
}

#[test]
fn wall_disk_with_a_bad_radius_or_position() {
    let mut s = rough();
    s.wall_disks[2].ball.radius = 0.0;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "wall disk 2 has radius 0 m, expected a positive radius"
    );
    let mut s = rough();
    s.wall_disks[4].pos.y = f64::NAN;
    let (_, msg) = err(&s);
    assert_eq!(
        msg,
        "wall disk 4 position y is NaN, expected a finite number"
    );
}
