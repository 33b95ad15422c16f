//! The pipe packing of the seed paper's experiment (issue "Initial state",
//! docs/model.md section 5): validity, the diameter and velocity statistics,
//! determinism, the monodisperse lattice, the bulk packing fraction, and the
//! errors of bad parameters.

use scene::packing::{
    band_fraction, pipe_packing, wall_rows, Packing, PackingError, PipePacking, CONTACT_GAP,
    MAX_DISKS, PHI0_MAX, PHI0_MIN, PHI0_TOL,
};
use scene::rough_wall::closest_approach;
use scene::{Disk, Material, RoughWall, Vec2, Wall, WallRole};
use serde::de::value::{Error as DeError, MapDeserializer};
use serde::Deserialize;
use std::sync::OnceLock;

/// The default packing, built once for the tests that only read it.
fn default_packing() -> &'static Packing {
    static P: OnceLock<Packing> = OnceLock::new();
    P.get_or_init(|| pipe_packing(&PipePacking::default()).expect("default packing"))
}

/// The monodisperse packing (`w0 = 0`), otherwise default.
fn mono_packing() -> &'static Packing {
    static P: OnceLock<Packing> = OnceLock::new();
    P.get_or_init(|| {
        pipe_packing(&PipePacking {
            w0_m: 0.0,
            ..PipePacking::default()
        })
        .expect("monodisperse packing")
    })
}

/// Every pair closer than `factor` times its contact distance.
fn pairs_closer_than(disks: &[Disk], factor: f64) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for i in 0..disks.len() {
        for j in i + 1..disks.len() {
            let s = disks[i].radius() + disks[j].radius();
            let d = (disks[i].pos - disks[j].pos).length();
            if d < factor * s {
                out.push((i, j, d / s));
            }
        }
    }
    out
}

fn v_rms(disks: &[Disk]) -> f64 {
    (disks.iter().map(|d| d.vel.length_squared()).sum::<f64>() / disks.len() as f64).sqrt()
}

fn momentum(disks: &[Disk]) -> Vec2 {
    disks.iter().fold(Vec2::ZERO, |acc, d| acc + d.mass * d.vel)
}

#[test]
fn default_packing_is_a_valid_pipe_of_1600_disks() {
    let p = PipePacking::default();
    let k = default_packing();
    let s = &k.scene;
    s.validate().unwrap();
    assert_eq!(s.disks.len(), 1600);
    // The pipe: side walls at x = 0 and x = L facing in, the bottom at y = 0.
    assert_eq!(s.walls.len(), 3);
    let bottom = &s.walls[s.wall_with_role(WallRole::Bottom).expect("a bottom")];
    assert_eq!(bottom.point().y, 0.0);
    assert_eq!(bottom.normal(), Vec2::Y);
    assert_eq!(bottom.material, p.bottom_material);
    let sides: Vec<_> = s
        .walls
        .iter()
        .filter(|w| w.role == WallRole::Side)
        .collect();
    assert_eq!(sides.len(), 2);
    assert_eq!((sides[0].point().x, sides[0].normal()), (0.0, Vec2::X));
    assert_eq!(
        (sides[1].point().x, sides[1].normal()),
        (p.width_m, Vec2::NEG_X)
    );
    assert!(sides.iter().all(|w| w.material == Material::FIG1_WALL));
    assert_eq!(s.material, Material::default());
    assert_eq!(s.gravity, Vec2::new(0.0, -9.81));
    // The outflow well below the bottom, the domain around pipe and pile.
    assert_eq!(s.outflow_y, Some(-p.outflow_depth_m));
    assert_eq!(s.domain.min, Vec2::new(0.0, -p.outflow_depth_m));
    assert_eq!(s.domain.max, Vec2::new(p.width_m, k.top_m + p.headroom_m));
    let top = s
        .disks
        .iter()
        .map(|d| d.pos.y + d.radius())
        .fold(0.0, f64::max);
    assert_eq!(k.top_m, top);
    // Masses are glass cylinders of unit length: rho pi a^2.
    for d in &s.disks {
        let m = 2500.0 * std::f64::consts::PI * d.radius() * d.radius();
        assert!((d.mass - m).abs() <= 1e-15 * m, "mass {} for {}", d.mass, m);
    }
    // The relaxation met both criteria, and the final lift stayed a small
    // correction: unloaded overlaps are below 1e-4 of a contact distance,
    // which over ~80 layers, amplified where contacts lean (a vertical lift
    // clears an overlap delta on a contact at angle t from the vertical only
    // after delta / cos t), gave at most 0.036 d0 over seeds 1-10; a tenth
    // of a diameter bounds it.
    let r = k.relaxation.expect("polydisperse packings are relaxed");
    assert!(r.converged, "{r:?}");
    assert!(r.max_lift_m < 0.1 * p.d0_m, "{r:?}");
}

#[test]
fn no_two_disks_come_closer_than_the_construction_distance() {
    // Stricter than validate() (which admits 1e-10 relative overlap): the
    // generator keeps every pair at (a_i + a_j)(1 + CONTACT_GAP) or more,
    // up to round-off of the positions (1e-15 relative, far below the gap).
    for k in [default_packing(), mono_packing()] {
        let close = pairs_closer_than(&k.scene.disks, 1.0 + 0.5 * CONTACT_GAP);
        assert!(
            close.is_empty(),
            "pairs too close: {:?}",
            &close[..close.len().min(5)]
        );
        for (i, d) in k.scene.disks.iter().enumerate() {
            for w in &k.scene.walls {
                // Walls are touched exactly: only round-off of L - (L - a).
                assert!(
                    w.distance(d.pos) >= d.radius() * (1.0 - 1e-12),
                    "disk {i} crosses {}",
                    w.name
                );
            }
        }
    }
}

#[test]
fn every_disk_rests_on_the_floor_or_a_disk_below() {
    // After the final drop each disk touches, at the construction distance
    // (to round-off, 1e-12), the floor or a disk whose centre is lower.
    for k in [default_packing(), mono_packing()] {
        let disks = &k.scene.disks;
        for (i, d) in disks.iter().enumerate() {
            let on_floor = d.pos.y <= d.radius() * (1.0 + 1e-12);
            let on_disk = disks.iter().any(|o| {
                let s = (d.radius() + o.radius()) * (1.0 + CONTACT_GAP);
                o.pos.y < d.pos.y && (d.pos - o.pos).length() <= s * (1.0 + 1e-12)
            });
            assert!(
                on_floor || on_disk,
                "disk {i} at {:?} rests on nothing",
                d.pos
            );
        }
    }
}

#[test]
fn diameters_are_uniform_in_the_range() {
    let p = PipePacking::default();
    let disks = &default_packing().scene.disks;
    let (lo, hi) = (p.d0_m - p.w0_m, p.d0_m + p.w0_m);
    let d: Vec<f64> = disks.iter().map(|d| 2.0 * d.radius()).collect();
    assert!(
        d.iter().all(|&d| (lo..=hi).contains(&d)),
        "a diameter outside [{lo}, {hi}]"
    );
    // Uniform on [d0 - w0, d0 + w0]: mean d0, standard deviation w0/sqrt(3).
    // The sample mean of 1600 has standard error w0/sqrt(3)/40 = 2.9e-6 m;
    // 5 standard errors bound it. The sample variance (relative standard
    // error sqrt(0.8/n) = 2.2 %) within 12 %, 5 standard errors.
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    let se = p.w0_m / 3f64.sqrt() / n.sqrt();
    assert!((mean - p.d0_m).abs() < 5.0 * se, "mean diameter {mean}");
    let var0 = p.w0_m * p.w0_m / 3.0;
    assert!((var / var0 - 1.0).abs() < 0.12, "variance {var} vs {var0}");
    // Both ends of the range are reached: the 1 % tails hold ~16 disks each.
    assert!(d.iter().any(|&x| x < lo + 0.02 * p.w0_m) && d.iter().any(|&x| x > hi - 0.02 * p.w0_m));
}

#[test]
fn velocities_have_the_rms_exactly_no_net_momentum_and_no_spin() {
    for (k, v0) in [(default_packing(), 0.03), (mono_packing(), 0.03)] {
        let disks = &k.scene.disks;
        // Round-off of sums over 1600 terms: 1e-13 relative is ~100 ulps.
        assert!(
            (v_rms(disks) / v0 - 1.0).abs() < 1e-13,
            "v_rms {}",
            v_rms(disks)
        );
        let mass: f64 = disks.iter().map(|d| d.mass).sum();
        let p = momentum(disks);
        // Zero to round-off against the scale of the momenta, M v_rms.
        assert!(p.length() < 1e-13 * mass * v0, "net momentum {p:?}");
        assert!(disks.iter().all(|d| d.spin == 0.0));
        // Random directions: both signs of both components are common.
        let up = disks.iter().filter(|d| d.vel.y > 0.0).count();
        let right = disks.iter().filter(|d| d.vel.x > 0.0).count();
        // Binomial(1600, 1/2): standard deviation 20; 6 of them.
        assert!(
            (680..=920).contains(&up) && (680..=920).contains(&right),
            "{up} up, {right} right"
        );
    }
}

#[test]
fn other_rms_speeds_and_rest() {
    for v0 in [0.06, 1e-3] {
        let k = pipe_packing(&PipePacking {
            n: 200,
            v_rms_m_s: v0,
            ..PipePacking::default()
        })
        .unwrap();
        // As above: round-off of a 200-term sum.
        assert!((v_rms(&k.scene.disks) / v0 - 1.0).abs() < 1e-13);
    }
    let k = pipe_packing(&PipePacking {
        n: 200,
        v_rms_m_s: 0.0,
        ..PipePacking::default()
    })
    .unwrap();
    assert!(k.scene.disks.iter().all(|d| d.vel == Vec2::ZERO));
}

#[test]
fn same_seed_same_bits_other_seed_other_packing() {
    let p = PipePacking {
        n: 400,
        ..PipePacking::default()
    };
    let bits = |k: &Packing| -> Vec<u64> {
        k.scene
            .disks
            .iter()
            .flat_map(|d| {
                [
                    d.pos.x,
                    d.pos.y,
                    d.vel.x,
                    d.vel.y,
                    d.radius(),
                    d.mass,
                    d.spin,
                ]
            })
            .map(f64::to_bits)
            .collect()
    };
    let a = pipe_packing(&p).unwrap();
    let b = pipe_packing(&p).unwrap();
    assert_eq!(bits(&a), bits(&b));
    let c = pipe_packing(&PipePacking {
        seed: 2,
        ..p.clone()
    })
    .unwrap();
    let (ra, rc): (Vec<f64>, Vec<f64>) = (
        a.scene.disks.iter().map(|d| d.radius()).collect(),
        c.scene.disks.iter().map(|d| d.radius()).collect(),
    );
    assert!(
        ra.iter().zip(&rc).filter(|(x, y)| x != y).count() > 390,
        "seeds 1 and 2 draw the same diameters"
    );
    assert_ne!(bits(&a), bits(&c));
    // The monodisperse lattice does not depend on the seed; its velocities do.
    let mono = |seed| {
        pipe_packing(&PipePacking {
            w0_m: 0.0,
            seed,
            ..p.clone()
        })
        .unwrap()
    };
    let (m1, m2) = (mono(1), mono(2));
    assert!(m1
        .scene
        .disks
        .iter()
        .zip(&m2.scene.disks)
        .all(|(x, y)| x.pos == y.pos));
    assert!(m1
        .scene
        .disks
        .iter()
        .zip(&m2.scene.disks)
        .any(|(x, y)| x.vel != y.vel));
}

#[test]
fn monodisperse_packing_is_the_triangular_lattice() {
    let p = PipePacking::default();
    let k = mono_packing();
    let disks = &k.scene.disks;
    let d0 = p.d0_m;
    assert!(disks.iter().all(|d| d.radius() == 0.5 * d0));
    assert!(k.relaxation.is_none());
    // Rows sqrt(3)/2 d0 apart: every centre height is a + r h.
    let h = 0.5 * 3f64.sqrt() * d0 * (1.0 + CONTACT_GAP);
    for d in disks {
        let r = (d.pos.y - 0.5 * d0) / h;
        assert!(
            (r - r.round()).abs() < 1e-9,
            "centre at y = {} is not on a row",
            d.pos.y
        );
    }
    // Rows of 20 (touching the left wall) and 19 (offset d0/2): L = 20.2 d0.
    let row = |r: usize| {
        disks
            .iter()
            .filter(|d| ((d.pos.y - 0.5 * d0) / h).round() as usize == r)
            .count()
    };
    assert_eq!((row(0), row(1), row(2), row(3)), (20, 19, 20, 19));
    // Each disk away from the walls (centre more than 1.3 d0 from both; the
    // odd rows end 1 and 1.2 d0 from them) and from the bottom row and the
    // top two rows touches exactly 6 others: the triangular lattice. Touching
    // means at the construction distance to 1e-9 (round-off of k s sums).
    let y_top = disks.iter().map(|d| d.pos.y).fold(0.0, f64::max);
    let interior: Vec<usize> = (0..disks.len())
        .filter(|&i| {
            let q = disks[i].pos;
            q.x > 1.3 * d0 && q.x < p.width_m - 1.3 * d0 && q.y > d0 && q.y < y_top - d0
        })
        .collect();
    // 76 full rows, 17 or 18 interior disks each: over 1300.
    assert!(
        interior.len() > 1300,
        "only {} interior disks",
        interior.len()
    );
    for &i in &interior {
        let mut touching = 0;
        for (j, o) in disks.iter().enumerate() {
            let dist = (o.pos - disks[i].pos).length();
            if j != i && dist < d0 * (1.0 + 1e-6) {
                assert!(dist >= d0, "disks {i} and {j} overlap");
                touching += 1;
            }
        }
        assert_eq!(
            touching, 6,
            "disk {i} at {:?} touches {touching}",
            disks[i].pos
        );
    }
    // Bulk fraction of the lattice in the pipe: 19.5 disks per row of
    // height sqrt(3)/2 d0 in a width of 20.2 d0, 19.5 pi / (4 20.2 sqrt(3)/2)
    // = 0.8755. The band's edges cut rows: the line density varies by at
    // most 0.12 about its mean with period 2 h, which moves the band mean by
    // at most 2 * 0.12 * h / (band height, 67 d0) = 0.003.
    let lattice = 19.5 * std::f64::consts::PI / (4.0 * 20.2 * 0.5 * 3f64.sqrt());
    let bulk = k.bulk_fraction.unwrap();
    assert!(
        (bulk - lattice).abs() < 0.004,
        "bulk {bulk} vs lattice {lattice}"
    );
}

#[test]
fn polydisperse_bulk_packing_fraction_is_about_0_84() {
    let p = PipePacking::default();
    let k = default_packing();
    let (y0, y1) = k.bulk_band_m.unwrap();
    assert_eq!(y0, 2.0 * p.d0_m);
    assert!((y1 - (k.top_m - 3.0 * p.d0_m)).abs() < 1e-15);
    let bulk = k.bulk_fraction.unwrap();
    // The paper's "about 0.84" (docs/model.md section 5). Band 0.84 +- 0.015:
    // seeds 1-10 give 0.831-0.835 (the flat walls' first layer costs ~0.007
    // against the core's 0.840), and the unrelaxed sequential deposit gives
    // 0.81, outside: a relaxation that did nothing fails here.
    assert!(
        (0.825..=0.855).contains(&bulk),
        "bulk packing fraction {bulk}"
    );
    // The whole pile includes the loose top layers: lower, but not by much
    // (the top is about one layer of 76).
    assert!(
        k.whole_fraction < bulk && k.whole_fraction > bulk - 0.02,
        "whole {}",
        k.whole_fraction
    );
    // Same mass, height: the pile is 1600 disk areas over L phi_whole.
    let area: f64 = k
        .scene
        .disks
        .iter()
        .map(|d| std::f64::consts::PI * d.radius().powi(2))
        .sum();
    assert!((k.whole_fraction - area / (p.width_m * k.top_m)).abs() < 1e-12);
}

#[test]
fn band_fraction_clips_disks_exactly() {
    let a = 1.0;
    let disk = Disk::new(Vec2::new(5.0, 3.0), a, 1.0);
    // Fully inside: its area over the band's. Cut through the centre: half.
    // Round-off only.
    let pi = std::f64::consts::PI;
    assert!((band_fraction(&[disk], 10.0, 0.0, 10.0) - pi / 100.0).abs() < 1e-15);
    assert!((band_fraction(&[disk], 10.0, 3.0, 8.0) - 0.5 * pi / 50.0).abs() < 1e-15);
    assert_eq!(band_fraction(&[disk], 10.0, 5.0, 8.0), 0.0);
}

#[test]
fn small_and_narrow_piles() {
    // One disk at rest; two disks; a pipe exactly one largest diameter wide
    // (a column); a monodisperse pipe too narrow for offset rows.
    let cases = [
        PipePacking {
            n: 1,
            v_rms_m_s: 0.0,
            ..PipePacking::default()
        },
        PipePacking {
            n: 2,
            ..PipePacking::default()
        },
        PipePacking {
            n: 30,
            width_m: 1e-3 + 0.2e-3,
            ..PipePacking::default()
        },
        PipePacking {
            n: 30,
            w0_m: 0.0,
            width_m: 1.2e-3,
            ..PipePacking::default()
        },
    ];
    for p in cases {
        let k = pipe_packing(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        k.scene.validate().unwrap();
        assert_eq!(k.scene.disks.len(), p.n);
        assert!(pairs_closer_than(&k.scene.disks, 1.0).is_empty());
        if p.n >= 30 {
            // A column of 30 disks is about 30 d0 high: a bulk band exists.
            assert!(k.top_m > 25e-3 && k.bulk_fraction.is_some(), "{p:?}");
        } else {
            // Lower than 5 d0: no bulk band.
            assert!(k.bulk_fraction.is_none() && k.bulk_band_m.is_none());
        }
    }
    let k = pipe_packing(&PipePacking {
        n: 1,
        v_rms_m_s: 0.0,
        ..PipePacking::default()
    })
    .unwrap();
    // Alone on the floor in the left corner.
    let d = &k.scene.disks[0];
    assert!(
        (d.pos - Vec2::splat(d.radius())).length() < 1e-15,
        "{:?}",
        d.pos
    );
}

#[test]
fn default_builds_well_under_a_second() {
    // Measured 0.24 s of CPU in release (0.3-0.5 s wall on 2 shared cores).
    // 5 s leaves room for a loaded machine while still catching a blow-up of
    // the relaxation. Unoptimised builds run it tens of times slower, so
    // there only a hang is caught.
    let bound = if cfg!(debug_assertions) { 120.0 } else { 5.0 };
    let t = std::time::Instant::now();
    let k = pipe_packing(&PipePacking {
        seed: 3,
        ..PipePacking::default()
    })
    .unwrap();
    assert_eq!(k.scene.disks.len(), 1600);
    assert!(t.elapsed().as_secs_f64() < bound, "took {:?}", t.elapsed());
}

fn message(p: PipePacking) -> String {
    let e = pipe_packing(&p).expect_err("parameters should be rejected");
    assert_eq!(p.validate().expect_err("validate rejects them too"), e);
    e.to_string()
}

#[test]
fn bad_parameters_name_the_key_value_and_range() {
    let d = PipePacking::default;
    let cases: Vec<(PipePacking, String)> = vec![
        (PipePacking { n: 0, ..d() }, format!("packing parameter n = 0 is out of range, expected 1 <= n <= {MAX_DISKS}")),
        (PipePacking { n: MAX_DISKS + 1, ..d() }, format!("packing parameter n = {} is out of range, expected 1 <= n <= {MAX_DISKS}", MAX_DISKS + 1)),
        (PipePacking { n: 1, ..d() }, "packing parameter n = 1 is out of range, expected n >= 2 when v_rms_m_s > 0 (one disk cannot move with zero total momentum)".into()),
        (PipePacking { d0_m: 0.0, ..d() }, "packing parameter d0_m = 0 is out of range, expected a finite d0_m > 0".into()),
        (PipePacking { d0_m: f64::NAN, ..d() }, "packing parameter d0_m = NaN is out of range, expected a finite d0_m > 0".into()),
        (PipePacking { w0_m: 0.5e-3, ..d() }, "packing parameter w0_m = 0.0005 is out of range, expected 0 <= w0_m < d0_m / 2 = 0.0005".into()),
        (PipePacking { w0_m: -1e-4, ..d() }, "packing parameter w0_m = -0.0001 is out of range, expected 0 <= w0_m < d0_m / 2 = 0.0005".into()),
        (PipePacking { width_m: 1.1e-3, ..d() }, "packing parameter width_m = 0.0011 is out of range, expected width_m >= d0_m + w0_m = 0.0012000000000000001 (the largest diameter)".into()),
        (PipePacking { width_m: 2e3, ..d() }, "packing parameter width_m = 2000 is out of range, expected width_m <= 1e6 d0_m = 1000".into()),
        (PipePacking { v_rms_m_s: -0.03, ..d() }, "packing parameter v_rms_m_s = -0.03 is out of range, expected a finite v_rms_m_s >= 0".into()),
        (PipePacking { density_kg_m3: 0.0, ..d() }, "packing parameter density_kg_m3 = 0 is out of range, expected a finite density_kg_m3 > 0".into()),
        (PipePacking { outflow_depth_m: 0.0, ..d() }, "packing parameter outflow_depth_m = 0 is out of range, expected a finite outflow_depth_m > 0".into()),
        (PipePacking { headroom_m: f64::INFINITY, ..d() }, "packing parameter headroom_m = inf is out of range, expected a finite headroom_m >= 0".into()),
        (PipePacking { disk_material: Material::new(1.5, 0.5, 0.5), ..d() }, "packing parameter disk_material: eps = 1.5 is out of range, expected 0 <= eps <= 1".into()),
        (PipePacking { wall_material: Material::new(0.99, -1.0, 0.5), ..d() }, "packing parameter wall_material: mu = -1 is out of range, expected a finite mu >= 0".into()),
        (PipePacking { bottom_material: Material::new(0.99, 10.0, 2.0), ..d() }, "packing parameter bottom_material: beta0 = 2 is out of range, expected -1 <= beta0 <= 1".into()),
    ];
    for (p, expected) in cases {
        assert_eq!(message(p), expected);
    }
    // The error says which field the material came from.
    let e = pipe_packing(&PipePacking {
        wall_material: Material::new(2.0, 0.5, 0.5),
        ..d()
    })
    .unwrap_err();
    assert!(
        matches!(
            e,
            PackingError::Material {
                key: "wall_material",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn parameters_deserialize_with_defaults_and_reject_unknown_keys() {
    let from = |entries: Vec<(&'static str, f64)>| {
        PipePacking::deserialize(MapDeserializer::<_, DeError>::new(entries.into_iter()))
    };
    let p = from(vec![("w0_m", 0.0), ("v_rms_m_s", 0.06)]).unwrap();
    assert_eq!(
        p,
        PipePacking {
            w0_m: 0.0,
            v_rms_m_s: 0.06,
            ..PipePacking::default()
        }
    );
    let e = from(vec![("w0", 0.0)]).unwrap_err().to_string();
    assert!(e.starts_with("unknown field `w0`, expected one of"), "{e}");
}

// ---------------------------------------------------------------------
// Rough walls and the initial packing fraction (issue "Rough walls").

/// The packing with rough walls (the default row: 1 mm disks on 1 mm
/// centres, centres on the wall lines), otherwise default.
fn rough_packing() -> &'static Packing {
    static P: OnceLock<Packing> = OnceLock::new();
    P.get_or_init(|| {
        pipe_packing(&PipePacking {
            rough: Some(RoughWall::default()),
            ..PipePacking::default()
        })
        .expect("rough packing")
    })
}

/// Polydisperse wall disks (w = 0.2 mm) on a monodisperse pile (w0 = 0).
fn rough_mono_packing() -> &'static Packing {
    static P: OnceLock<Packing> = OnceLock::new();
    P.get_or_init(|| {
        pipe_packing(&PipePacking {
            w0_m: 0.0,
            rough: Some(RoughWall {
                w_m: 0.2e-3,
                seed: 7,
                ..RoughWall::default()
            }),
            ..PipePacking::default()
        })
        .expect("rough monodisperse packing")
    })
}

/// Every (disk, wall disk) pair closer than `factor` times its contact
/// distance.
fn wall_disk_pairs_closer_than(k: &Packing, factor: f64) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for (i, d) in k.scene.disks.iter().enumerate() {
        for (j, w) in k.scene.wall_disks.iter().enumerate() {
            let s = d.radius() + w.radius();
            let r = (d.pos - w.pos).length();
            if r < factor * s {
                out.push((i, j, r / s));
            }
        }
    }
    out
}

#[test]
fn a_rough_row_covers_the_height_on_the_wall_line() {
    let left = Wall::vertical("left", 0.0, true, Material::FIG1_WALL);
    let right = Wall::vertical("right", 20.2e-3, false, Material::FIG1_WALL);
    let r = RoughWall {
        diameter_m: 1.2e-3,
        spacing_m: 0.9e-3,
        ..RoughWall::default()
    };
    let row = r.row(&left, 0, -50e-3, 80e-3).unwrap();
    // Centres y_k = -50 mm + k 0.9 mm up to the first at or above 80 mm:
    // ceil(130 / 0.9) + 1 = 146 disks; round-off of k s only (1e-15 m).
    assert_eq!(row.len(), 146);
    for (k, w) in row.iter().enumerate() {
        assert_eq!(w.pos.x, 0.0);
        assert_eq!(w.wall, 0);
        assert_eq!(w.radius(), 0.6e-3);
        assert!((w.pos.y - (-50e-3 + k as f64 * 0.9e-3)).abs() < 1e-15);
    }
    assert!(row.last().unwrap().pos.y >= 80e-3 && row[144].pos.y < 80e-3);
    // A recess sets the centres behind the line, on either wall.
    let recessed = RoughWall {
        recess_m: 0.2e-3,
        ..r.clone()
    };
    let row_r = recessed.row(&right, 1, 0.0, 5e-3).unwrap();
    assert!(row_r
        .iter()
        .all(|w| w.pos.x == 20.2e-3 + 0.2e-3 && w.wall == 1));
    let row_l = recessed.row(&left, 0, 0.0, 5e-3).unwrap();
    assert!(row_l.iter().all(|w| w.pos.x == -0.2e-3));
}

#[test]
fn polydisperse_rows_differ_per_wall_and_extend_with_the_same_disks() {
    let left = Wall::vertical("left", 0.0, true, Material::FIG1_WALL);
    let right = Wall::vertical("right", 20.2e-3, false, Material::FIG1_WALL);
    let r = RoughWall {
        w_m: 0.2e-3,
        seed: 3,
        ..RoughWall::default()
    };
    let a = r.row(&left, 0, -50e-3, 100e-3).unwrap();
    let b = r.row(&right, 2, -50e-3, 100e-3).unwrap();
    let short = r.row(&left, 0, -50e-3, 20e-3).unwrap();
    // Diameters in [0.8, 1.2] mm, spread over it: with 151 uniform draws
    // the extremes lie within 0.02 mm of the ends except with probability
    // about 2 (1 - 0.05)^151 = 1e-3 (and the seed is fixed).
    let d: Vec<f64> = a.iter().map(|w| 2.0 * w.radius()).collect();
    assert!(d.iter().all(|&x| (0.8e-3..=1.2e-3).contains(&x)));
    let (lo, hi) = d
        .iter()
        .fold((1.0f64, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    assert!(lo < 0.82e-3 && hi > 1.18e-3, "{lo} {hi}");
    // The two walls draw from different streams.
    assert!(a.iter().zip(&b).any(|(p, q)| p.radius() != q.radius()));
    // A shorter row is a prefix of the longer one, bit for bit.
    assert_eq!(&a[..short.len()], &short[..]);
    // The same seed gives the same row.
    assert_eq!(a, r.row(&left, 0, -50e-3, 100e-3).unwrap());
}

#[test]
fn closest_approach_of_a_pocket() {
    let left = Wall::vertical("left", 0.0, true, Material::FIG1_WALL);
    // Touching equal wall disks (radius 0.5 mm, spacing 1 mm) and a disk of
    // radius 0.5 mm: it sits in a pocket at sqrt(1^2 - 0.5^2) mm from the
    // wall line. Round-off only (1e-15 m).
    let row = RoughWall::default().row(&left, 0, 0.0, 10e-3).unwrap();
    let c = closest_approach(&row, &left, 0.5e-3);
    assert!((c - 0.75f64.sqrt() * 1e-3).abs() < 1e-15, "{c}");
    // A row with gaps wider than the disk lets it reach the flat wall.
    let sparse = RoughWall {
        spacing_m: 3e-3,
        ..RoughWall::default()
    }
    .row(&left, 0, 0.0, 10e-3)
    .unwrap();
    assert_eq!(closest_approach(&sparse, &left, 0.5e-3), 0.5e-3);
    // Deeply recessed disks spaced apart: the pocket lies behind the flat
    // wall, which then holds the disk at its radius.
    let recessed = RoughWall {
        recess_m: 0.45e-3,
        spacing_m: 1.4e-3,
        ..RoughWall::default()
    }
    .row(&left, 0, 0.0, 10e-3)
    .unwrap();
    assert_eq!(closest_approach(&recessed, &left, 0.5e-3), 0.5e-3);
}

#[test]
fn bad_rough_wall_parameters_name_the_key_value_and_range() {
    let d = RoughWall::default;
    let cases: Vec<(RoughWall, &str)> = vec![
        (RoughWall { diameter_m: 0.0, ..d() }, "packing parameter rough.diameter_m = 0 is out of range, expected a finite diameter_m > 0"),
        (RoughWall { w_m: 0.5e-3, ..d() }, "packing parameter rough.w_m = 0.0005 is out of range, expected 0 <= w_m < diameter_m / 2 = 0.0005"),
        (RoughWall { spacing_m: 0.0, ..d() }, "packing parameter rough.spacing_m = 0 is out of range, expected 0 < spacing_m <= 100 diameter_m = 0.1"),
        (RoughWall { recess_m: 0.5e-3, ..d() }, "packing parameter rough.recess_m = 0.0005 is out of range, expected 0 <= recess_m < (diameter_m - w_m) / 2 = 0.0005"),
    ];
    for (r, expected) in cases {
        assert_eq!(r.validate().unwrap_err().to_string(), expected);
        let p = PipePacking {
            rough: Some(r),
            ..PipePacking::default()
        };
        assert_eq!(message(p), expected);
    }
    // Only vertical walls take a row.
    let floor = Wall::floor("bottom", 0.0, Material::FIG1_WALL);
    let e = d().row(&floor, 2, 0.0, 1e-3).unwrap_err().to_string();
    assert!(e.contains("expected a vertical wall"), "{e}");
}

#[test]
fn rough_packings_overlap_nothing_and_stay_in_front_of_the_rows() {
    for k in [rough_packing(), rough_mono_packing()] {
        let s = &k.scene;
        s.validate().unwrap();
        assert_eq!(s.disks.len(), 1600);
        // Construction distance, as for flat walls: disk-disk and
        // disk-wall-disk (round-off of the positions is 1e-15 relative).
        let close = pairs_closer_than(&s.disks, 1.0 + 0.5 * CONTACT_GAP);
        assert!(close.is_empty(), "{:?}", &close[..close.len().min(5)]);
        let close = wall_disk_pairs_closer_than(k, 1.0 + 0.5 * CONTACT_GAP);
        assert!(close.is_empty(), "{:?}", &close[..close.len().min(5)]);
        // Rows on both side walls from the outflow level to above the top
        // of the domain, one wall disk per millimetre.
        for wall in [0, 1] {
            let row: Vec<_> = s.wall_disks.iter().filter(|w| w.wall == wall).collect();
            let y_lo = row.iter().map(|w| w.pos.y).fold(f64::INFINITY, f64::min);
            let y_hi = row
                .iter()
                .map(|w| w.pos.y)
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(y_lo, s.outflow_y.unwrap());
            assert!(y_hi >= s.domain.max.y, "{y_hi}");
            assert!(row.iter().all(|w| w.pos.x == s.walls[wall].point().x));
        }
        // No disk behind a row: every centre at least the pocket distance
        // of the smallest disk from its wall line (a lower bound; 1e-12
        // relative for round-off).
        let a_min = s.disks.iter().map(|d| d.radius()).fold(1.0, f64::min);
        for wall in [0, 1] {
            let row: Vec<_> = s
                .wall_disks
                .iter()
                .filter(|w| w.wall == wall)
                .copied()
                .collect();
            let bound = closest_approach(&row, &s.walls[wall], a_min);
            assert!(bound > a_min, "the rows are tight: {bound}");
            for (i, d) in s.disks.iter().enumerate() {
                let dist = s.walls[wall].distance(d.pos);
                assert!(dist >= bound * (1.0 - 1e-12), "disk {i}: {dist} < {bound}");
            }
        }
    }
    // The polydisperse pile is relaxed; as for flat walls (above), the lift
    // stays below a tenth of d0. The monodisperse one is the lattice between
    // the rows' tips.
    let r = rough_packing()
        .relaxation
        .expect("deposited piles are relaxed");
    assert!(r.converged && r.max_lift_m < 0.1e-3, "{r:?}");
    let mono = &rough_mono_packing().scene;
    assert!(rough_mono_packing().relaxation.is_none());
    let x_min = mono.disks.iter().map(|d| d.pos.x).fold(1.0, f64::min);
    // Largest wall disk 0.6 mm (w = 0.2 mm) plus the disk's 0.5 mm.
    assert!((x_min - 1.1e-3).abs() < 1e-15, "{x_min}");
}

#[test]
fn rough_walls_rest_every_disk_and_report_a_bulk_fraction() {
    for k in [rough_packing(), rough_mono_packing()] {
        let s = &k.scene;
        for (i, d) in s.disks.iter().enumerate() {
            let touches = |q: Vec2, r: f64| {
                let sd = (d.radius() + r) * (1.0 + CONTACT_GAP);
                q.y < d.pos.y && (d.pos - q).length() <= sd * (1.0 + 1e-12)
            };
            let on_floor = d.pos.y <= d.radius() * (1.0 + 1e-12);
            let on_disk = s.disks.iter().any(|o| touches(o.pos, o.radius()));
            let on_wall_disk = s.wall_disks.iter().any(|w| touches(w.pos, w.radius()));
            assert!(
                on_floor || on_disk || on_wall_disk,
                "disk {i} rests on nothing"
            );
        }
        // The wall disks take pi/8 d0 of the width per wall (half disks of
        // 1 mm on 1 mm centres), 0.039 of L: the moving disks' bulk fraction
        // over L is below the flat walls' 0.83 by about that, and the pile is
        // a dense random (or, for w0 = 0, partly crystalline) packing.
        // Measured 0.80-0.83 (docs/rough-walls.md); 0.76-0.86 catches a
        // relaxation that did nothing (0.77 for the bare deposit) or
        // a loss of the wall disks.
        let bulk = k.bulk_fraction.unwrap();
        assert!(
            (0.78..=0.86).contains(&bulk),
            "bulk {bulk} {:?}",
            k.relaxation
        );
    }
}

#[test]
fn phi0_dilates_the_pile_to_the_target() {
    for (rough, phi0) in [
        (None, 0.80),
        (Some(RoughWall::default()), 0.75),
        (None, 0.6),
    ] {
        for w0_m in [0.2e-3, 0.0] {
            let p = PipePacking {
                n: 600,
                w0_m,
                rough: rough.clone(),
                phi0: Some(phi0),
                ..PipePacking::default()
            };
            let k = pipe_packing(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            let bulk = k.bulk_fraction.unwrap();
            // The stated tolerance of the dilation.
            assert!((bulk - phi0).abs() <= PHI0_TOL, "{bulk} vs {phi0}");
            assert!(k.relaxed_bulk_fraction.unwrap() > phi0);
            assert!(k.dilation.unwrap() > 1.0);
            k.scene.validate().unwrap();
            let close = pairs_closer_than(&k.scene.disks, 1.0 + 0.5 * CONTACT_GAP);
            assert!(close.is_empty(), "{:?}", &close[..close.len().min(5)]);
            let close = wall_disk_pairs_closer_than(&k, 1.0 + 0.5 * CONTACT_GAP);
            assert!(close.is_empty(), "{:?}", &close[..close.len().min(5)]);
        }
    }
}

#[test]
fn phi0_out_of_reach_is_refused() {
    // Above the relaxed pile's own fraction (0.83 by default): refused,
    // naming both numbers.
    let e = pipe_packing(&PipePacking {
        n: 600,
        phi0: Some(0.9),
        ..PipePacking::default()
    })
    .unwrap_err();
    assert!(matches!(e, PackingError::Phi0TooDense { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.starts_with("phi0 = 0.9 is above the bulk packing fraction 0.8"),
        "{m}"
    );
    assert_eq!(
        message(PipePacking {
            phi0: Some(0.2),
            ..PipePacking::default()
        }),
        format!("packing parameter phi0 = 0.2 is out of range, expected {PHI0_MIN} <= phi0 <= {PHI0_MAX}")
    );
    // A pile too low for a bulk band has no fraction to set.
    let e = pipe_packing(&PipePacking {
        n: 20,
        phi0: Some(0.7),
        ..PipePacking::default()
    })
    .unwrap_err();
    assert!(matches!(e, PackingError::Phi0Unreached { .. }), "{e:?}");
}

#[test]
fn flat_walls_stay_the_default() {
    let p = PipePacking::default();
    assert_eq!((p.rough.clone(), p.phi0), (None, None));
    let k = default_packing();
    assert!(k.scene.wall_disks.is_empty());
    assert_eq!((k.relaxed_bulk_fraction, k.dilation), (None, None));
}

/// Packing fractions with rough walls for docs/packing.md and
/// docs/rough-walls.md (run by hand:
/// `cargo test -p scene --release --test packing -- --ignored --nocapture`).
#[test]
#[ignore]
fn report_rough_fractions() {
    for (w0_m, wall_w) in [(0.2e-3, 0.0), (0.2e-3, 0.2e-3), (0.0, 0.0), (0.0, 0.2e-3)] {
        for seed in 1..=5u64 {
            let t = std::time::Instant::now();
            let k = pipe_packing(&PipePacking {
                w0_m,
                seed,
                rough: Some(RoughWall {
                    w_m: wall_w,
                    seed,
                    ..RoughWall::default()
                }),
                ..PipePacking::default()
            })
            .unwrap();
            println!(
                "w0 {w0_m:e} wall w {wall_w:e} seed {seed}: bulk {:.4} whole {:.4} top {:.2} mm, {} wall disks, {:?} | {:?}",
                k.bulk_fraction.unwrap(),
                k.whole_fraction,
                k.top_m * 1e3,
                k.scene.wall_disks.len(),
                t.elapsed(),
                k.relaxation
            );
        }
    }
}

#[test]
fn wall_rows_redraw_the_scenes_wall_disks() {
    let p = PipePacking {
        rough: Some(RoughWall::default()),
        ..PipePacking::default()
    };
    let k = rough_packing();
    let again = wall_rows(&p, k.scene.domain.max.y).unwrap();
    assert_eq!(again, k.scene.wall_disks);
    // Lower rows are a prefix of each wall's row.
    let low = wall_rows(&p, 0.0).unwrap();
    for wall in [0, 1] {
        let a: Vec<_> = low.iter().filter(|w| w.wall == wall).collect();
        let b: Vec<_> = again.iter().filter(|w| w.wall == wall).collect();
        assert_eq!(&b[..a.len()], &a[..]);
    }
    assert!(wall_rows(&PipePacking::default(), 1.0).unwrap().is_empty());
}
