//! The pipe packing of the seed paper's experiment (issue "Initial state",
//! physics.md section 5): validity, the diameter and velocity statistics,
//! determinism, the monodisperse lattice, the bulk packing fraction, and the
//! errors of bad parameters.

use scene::packing::{
    band_fraction, pipe_packing, Packing, PackingError, PipePacking, CONTACT_GAP, MAX_DISKS,
};
use scene::{Disk, Material, Vec2, WallRole};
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
    // The paper's "about 0.84" (physics.md section 5). Band 0.84 +- 0.015:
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
        (PipePacking { wall_material: Material::new(0.99, -1.0, 0.5), ..d() }, "packing parameter wall_material: mu = -1 is out of range, expected mu >= 0".into()),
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
