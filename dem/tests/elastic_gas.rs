//! Where the "lost" energy of an elastic DEM gas goes (docs/dem.md,
//! "Elastic gases: energy in the springs").
//!
//! An elastic (`eps = 1`), smooth (`mu = 0`) soft-disk gas has no dashpot
//! and no tangential force, so nothing dissipates. Its kinetic energy is
//! nonetheless below the initial one: at any instant a share of the disks is
//! in contact, and each live contact holds `k_n delta^2 / 2` in its spring.
//! Counting that energy, `E = E_kin + sum_c k_n delta_c^2 / 2` is conserved
//! to the integrator's second order, while `E_kin` alone dips by about the
//! share of time a disk spends in contact times the normal share of the
//! relative kinetic energy.

use dem::{DemParams, Engine};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Partner, Periodic, Rect, Scene, Vec2, GLASS_DENSITY};
use std::f64::consts::PI;

/// `n = cols^2` equal disks (d = 1 mm) on a jittered square lattice in a
/// periodic square cell at area fraction `phi`, random directions at 1 m/s,
/// zero total momentum, no gravity, elastic and smooth.
fn gas(cols: usize, phi: f64, seed: u64) -> Scene {
    let a = 0.5e-3;
    let pitch = (PI * a * a / phi).sqrt();
    let side = cols as f64 * pitch;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(side, side)));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    s.material = Material::ELASTIC_SMOOTH;
    let mut rng = Pcg64::seed_from_u64(seed);
    let jitter = 0.45 * (pitch - 2.0 * a);
    let vel: Vec<Vec2> = (0..cols * cols)
        .map(|_| {
            let angle = 2.0 * PI * rng.random::<f64>();
            Vec2::new(angle.cos(), angle.sin())
        })
        .collect();
    let mean = vel.iter().copied().sum::<Vec2>() / vel.len() as f64;
    for (k, v) in vel.iter().enumerate() {
        let (c, r) = (k % cols, k / cols);
        let pos = Vec2::new(
            (c as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0),
            (r as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0),
        );
        s.add_disk(Disk::with_density(pos, a, GLASS_DENSITY).with_vel(*v - mean));
    }
    s.validate().expect("the lattice is a valid scene");
    s
}

/// Kinetic energy, J/m.
fn kinetic(e: &Engine) -> f64 {
    let s = e.snapshot();
    (0..s.len())
        .map(|k| {
            0.5 * s.mass[k] * s.vel[k].length_squared()
                + 0.25 * s.mass[k] * s.radius[k].powi(2) * s.spin[k].powi(2)
        })
        .sum()
}

/// Energy in the live contacts' springs, `k_n delta^2 / 2` with
/// `k_n = m_ij pi^2 / t_c^2` (eps = 1), J/m.
fn springs(e: &Engine, t_c: f64) -> f64 {
    let s = e.snapshot();
    let mut mass = vec![0.0; s.id.iter().max().map_or(0, |m| m + 1)];
    for k in 0..s.len() {
        mass[s.id[k]] = s.mass[k];
    }
    e.contacts()
        .map(|c| {
            let m_ij = match c.partner {
                Partner::Disk(j) => mass[c.i] * mass[j] / (mass[c.i] + mass[j]),
                Partner::Wall(_) => mass[c.i],
            };
            0.5 * m_ij * PI * PI / (t_c * t_c) * c.overlap * c.overlap
        })
        .sum()
}

struct Run {
    /// Mean kinetic energy over the second half, relative to the start.
    kin_mean: f64,
    /// Largest deviation of kinetic plus spring energy, relative.
    total_dev: f64,
    /// Mean number of live contacts per disk over the second half.
    contacts_per_disk: f64,
    /// Contacts that ended, times two (both partners), per disk.
    collisions_per_disk: f64,
}

fn run(cols: usize, phi: f64, t_c: f64, t_end: f64) -> Run {
    let s = gas(cols, phi, 1);
    let params = DemParams {
        t_c,
        ..Default::default()
    };
    let mut e = Engine::new(&s, params).expect("valid");
    let total = |e: &Engine| kinetic(e) + e.spring_energy().expect("spring-dashpot mode");
    let e0 = total(&e);
    let steps = (t_end / params.dt()).round() as usize;
    let (mut total_dev, mut kin_sum, mut live, mut count) = (0.0f64, 0.0, 0.0, 0);
    let n = s.disks.len() as f64;
    for step in 0..steps {
        e.step(&mut ()).expect("finite");
        let springs_engine = e.spring_energy().unwrap();
        // The engine's sum against one from the contact list (eps = 1,
        // mu = 0: normal springs only): the same terms, summed in the same
        // order, to round-off.
        let springs_here = springs(&e, t_c);
        assert!((springs_engine - springs_here).abs() <= 1e-12 * e0);
        total_dev = total_dev.max((total(&e) / e0 - 1.0).abs());
        if step >= steps / 2 {
            kin_sum += kinetic(&e) / e0;
            live += e.contacts().count() as f64 / n;
            count += 1;
        }
    }
    Run {
        kin_mean: kin_sum / count as f64,
        total_dev,
        contacts_per_disk: live / count as f64,
        collisions_per_disk: 2.0 * e.stats().contacts_ended as f64 / n,
    }
}

/// The dense case of docs/validation-fall-cooling.md: phi 0.45,
/// `t_c = 1e-4 s`, 1 m/s, 196 disks, 10 ms.
///
/// Nothing dissipates: kinetic plus spring energy stays within 5e-3 of its
/// start at every step. Reason for the bound: each contact's onset and end
/// err by at most `(pi dt / t_c)^2 / 4 = 1e-3` of the pair's energy
/// (docs/dem.md, "Integrator"), with either sign; over the run's ~2900
/// contacts, a pair holding ~1/100 of the energy, they add as a random walk
/// to ~8e-4 (worst case, all of one sign, 6e-2). Measured: 1.4e-4.
///
/// The kinetic energy alone sits below its start by what the springs hold.
/// A contact at a random moment holds on average half the pair's normal
/// relative energy `m_ij v_n^2 / 2`; weighted by collision rate, `<v_n^2>`
/// is `4 T / m` in 2D, so a contact holds `T / 2`, half a disk's mean
/// kinetic energy `T`: the kinetic deficit is half the number of live
/// contacts per disk. Measured: deficit 7.0e-2 against 0.5 x 0.149; bound
/// 20 % on their ratio (the contacts are not all binary at this density,
/// and the average is over 5 ms of 196 disks).
#[test]
fn dense_elastic_gas_keeps_kinetic_plus_spring_energy() {
    let r = run(14, 0.45, 1e-4, 10e-3);
    let deficit = 1.0 - r.kin_mean;
    eprintln!(
        "phi 0.45, t_c 1e-4: kinetic deficit {deficit:.4}, live contacts per disk {:.4}, total energy deviation {:.2e}, {:.1} collisions per disk",
        r.contacts_per_disk, r.total_dev, r.collisions_per_disk
    );
    assert!(r.total_dev < 5e-3, "total energy deviation {}", r.total_dev);
    assert!(
        deficit > 0.05,
        "the springs hold several percent: {deficit}"
    );
    let ratio = deficit / (0.5 * r.contacts_per_disk);
    assert!(
        (0.8..1.2).contains(&ratio),
        "deficit / (contacts / 2) = {ratio}"
    );
}

/// The kinetic deficit scales with `t_c` (a disk spends a share of time
/// `~ t_c / t_free` in contact): at phi 0.45, `t_c = 1e-5 s` holds about a
/// tenth of what `1e-4 s` holds. Measured on 64 disks over 4 ms: 8.3e-3
/// against 7.7e-2 (ratio 9.2). Bound: ratio 6 to 14 (the contacts at
/// `1e-4 s` are not all binary, and 64 disks fluctuate). The total energy
/// again within 5e-3 (see above; measured 8e-5 and 1.8e-4).
#[test]
fn kinetic_deficit_scales_with_contact_duration() {
    let long = run(8, 0.45, 1e-4, 4e-3);
    let short = run(8, 0.45, 1e-5, 4e-3);
    let ratio = (1.0 - long.kin_mean) / (1.0 - short.kin_mean);
    eprintln!(
        "deficits {:.3e} (1e-4 s), {:.3e} (1e-5 s), ratio {ratio:.2}; total deviations {:.1e}, {:.1e}",
        1.0 - long.kin_mean,
        1.0 - short.kin_mean,
        long.total_dev,
        short.total_dev
    );
    assert!((6.0..14.0).contains(&ratio), "ratio {ratio}");
    assert!(long.total_dev < 5e-3 && short.total_dev < 5e-3);
}
