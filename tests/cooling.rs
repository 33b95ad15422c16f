//! Regression tests of the cooling scenario (a granular gas of rough disks
//! in a periodic box without gravity): the event-driven engine against the
//! hard-disk equation of state and the mean-field cooling theory, the DEM
//! reference against the event-driven engine, and the case where the two
//! models legitimately differ (long soft contacts in a dense gas).
//!
//! Every run is seeded, so every figure below is reproducible; the bounds
//! quote the measured values and say why the margin is what it is.

use compare::scenario::cooling::{self, theory, CoolingParams, EngineRun};

/// The event-driven engine alone on the seeds `seed .. seed + runs`: the
/// ensemble mean (the test of the ED engine needs no DEM run).
fn ed_mean(p: &CoolingParams) -> (EngineRun, Vec<EngineRun>) {
    let times = cooling::schedule(p);
    let runs: Vec<EngineRun> = (0..p.runs as u64)
        .map(|k| {
            let q = CoolingParams {
                seed: p.seed + k,
                ..p.clone()
            };
            let (scene, _) = cooling::initial_scene(&q).unwrap();
            cooling::run_ed(&q, &scene, &times).unwrap().0
        })
        .collect();
    let refs: Vec<&EngineRun> = runs.iter().collect();
    (EngineRun::mean(&refs, cooling::gas(p).n), runs)
}

#[test]
fn elastic_gas_keeps_its_temperature_and_follows_henderson() {
    // eps = 1 and no friction: an elastic hard-disk fluid at area fraction
    // 0.3, 400 disks, two seeds of 300 ms (about 500 collisions per
    // particle each).
    let p = CoolingParams {
        phi: 0.3,
        eps: 1.0,
        mu: 0.0,
        beta0: -1.0,
        t_end_ms: 300.0,
        sample_ms: 10.0,
        runs: 2,
        ..CoolingParams::default()
    };
    let (m, runs) = ed_mean(&p);
    let t0 = m.t_tr[0];
    for r in &runs {
        // Elastic collisions conserve energy to round-off (1e-16 of the
        // pair's energy each, 1e5 collisions): 1e-10 leaves a factor 100.
        for &t in &r.t_tr {
            assert!((t / t0 - 1.0).abs() < 1e-10, "T_tr drifted to {}", t / t0);
        }
        // Smooth collisions leave the spins, which start at zero, alone:
        // only round-off of the (zero) tangential impulse, a spin of 1e-16
        // of the velocity scale over the radius, so T_rot ~ 1e-32 T0
        // (measured 4e-30 T0); 1e-20 T0 is still nothing physical.
        let max_rot = r.t_rot.iter().fold(0.0f64, |a, &b| a.max(b));
        assert!(max_rot < 1e-20 * t0, "T_rot reached {:e} T0", max_rot / t0);
    }
    let henderson = theory::pressure_factor(p.phi, 1.0);
    println!("Z = {} (Henderson {henderson})", m.z_mean);
    // Henderson's equation of state fits hard-disk simulations to a few
    // 1e-3 in the fluid at this density; the collision virial over 2e5
    // collisions has a statistical error near 1e-3 (the spread of the
    // impulses, 50 %, over the square root of the count); N = 400 adds an
    // O(1/N) finite-size shift. Measured: 2.0590 against 2.0638 (-0.23 %);
    // 1 % is four times that.
    assert!(
        (m.z_mean / henderson - 1.0).abs() < 0.01,
        "Z {} vs {henderson}",
        m.z_mean
    );
    // The collision rate is Enskog's with Henderson's g(sigma) (the same
    // g that gives the collisional part of Z): measured 506.5 against
    // 509.3 collisions per particle (-0.5 %); 3 % is six times that.
    let g = cooling::gas(&p);
    let tau_th = g.collision_frequency(t0) * p.t_end_ms * 1e-3;
    let tau = *m.tau.last().unwrap();
    println!("collisions per particle {tau} (Enskog {tau_th})");
    assert!((tau / tau_th - 1.0).abs() < 0.03, "{tau} vs {tau_th}");
}

/// Largest relative deviation of the ensemble-mean temperatures from the
/// mean-field theory, against collisions per particle: `(T_tr, T_rot)`,
/// `T_rot` relative to `T_tr` (it starts at zero).
fn theory_deviation(p: &CoolingParams) -> (f64, f64) {
    let (m, _) = ed_mean(p);
    let g = cooling::gas(p);
    let th = g.cool_in_collisions((m.t_tr[0], m.t_rot[0]), &m.tau, 20);
    let mut dev: (f64, f64) = (0.0, 0.0);
    for ((t_tr, t_rot), th) in m.t_tr.iter().zip(&m.t_rot).zip(&th) {
        dev.0 = dev.0.max((t_tr / th[0] - 1.0).abs());
        dev.1 = dev.1.max((t_rot - th[1]).abs() / th[0]);
    }
    println!(
        "mu = {}: {} collisions per particle, T_tr / T0 = {:.4} (theory {:.4}), largest deviations {dev:?}",
        p.mu,
        m.tau.last().unwrap(),
        m.t_tr.last().unwrap() / m.t_tr[0],
        th.last().unwrap()[0] / m.t_tr[0]
    );
    dev
}

#[test]
fn dilute_gas_cools_as_the_mean_field_theory_says() {
    // Area fraction 0.1, 400 disks, eps = 0.9, 8 seeds of 60 ms (about 11
    // collisions per particle), event-driven engine: the regime of the
    // theory (homogeneous, nearly uncorrelated). Smooth disks (Haff's law),
    // sticking contacts (the constant-beta two-temperature form) and the
    // Fig. 1 friction mu = 0.5, beta0 = 0.5 (the Coulomb form).
    let base = CoolingParams {
        runs: 8,
        ed_t_c_s: 0.0,
        ..CoolingParams::default()
    };
    let smooth = theory_deviation(&CoolingParams {
        mu: 0.0,
        ..base.clone()
    });
    let sticking = theory_deviation(&CoolingParams {
        mu: 1e6,
        ..base.clone()
    });
    let coulomb = theory_deviation(&base);
    // Haff's law: measured within 1.1 % over 15 collisions per particle.
    // The theory assumes a Maxwellian; the homogeneous cooling state of
    // inelastic disks is not quite one (its fourth cumulant a2 is of order
    // 1e-2 at eps = 0.9, van Noije and Ernst, Granular Matter 1, 57
    // (1998)), which shifts the cooling rate by about that much, and 8 x 400
    // disks leave a statistical error of a few 1e-3. 3 % is both and a
    // margin.
    assert!(smooth.0 < 0.03, "smooth: {smooth:?}");
    assert_eq!(
        smooth.1,
        smooth.1.min(1e-25),
        "smooth disks do not spin: {smooth:?}"
    );
    // Rough disks: T_tr within 2.1 % (sticking) and 1.5 % (Coulomb), T_rot
    // within 4.5 % and 3.7 % of T_tr. The two-temperature Maxwellian is
    // further from the true state of rough disks (the coupling of v and w
    // makes the distribution non-Gaussian, Santos, Kremer and dos Santos,
    // Phys. Fluids 23, 030604 (2011)), and T_rot, one degree of freedom of
    // 3200 disks, fluctuates by sqrt(2 / 3200) = 2.5 % of itself from
    // sample to sample. Bounds: 4 % for T_tr, 8 % for T_rot.
    for (name, d) in [("sticking", sticking), ("Coulomb", coulomb)] {
        assert!(d.0 < 0.04, "{name}: T_tr {d:?}");
        assert!(d.1 < 0.08, "{name}: T_rot {d:?}");
    }
}

/// Paired mean of `f(DEM) - f(ED)` over the realizations, and its standard
/// error.
fn paired(r: &cooling::CoolingRun, f: impl Fn(&EngineRun) -> f64) -> (f64, f64) {
    let d: Vec<f64> = r
        .realizations
        .iter()
        .map(|x| f(&x.dem) - f(&x.ed))
        .collect();
    compare::scenario::short_fall::mean_sem(&d)
}

#[test]
fn dem_cools_like_ed() {
    // 4 seeds of 200 disks at area fraction 0.25, eps = 0.9, mu = 0.5,
    // beta0 = 0.5, for 10 ms (7 collisions per particle; T_tr falls to 0.4
    // T0). The DEM contact duration, 1e-5 s, is 1 % of the collision time
    // (0.8 ms at the start), so the DEM should be a hard-disk gas to within
    // the statistics.
    use compare::harness::{MetricKind, Source};
    let p = CoolingParams {
        n: 200,
        phi: 0.25,
        t_end_ms: 10.0,
        ..CoolingParams::default()
    };
    let r = cooling::run(&p, &()).unwrap();
    let c = r.comparison().unwrap();
    let m = |series: &str, obs: &str, kind| {
        c.metric(series, obs, Source::Dem, Source::Ed, kind)
            .unwrap()
    };
    let t_tr = m("time", "T_tr", MetricKind::MaxRelErr);
    let t_rot = m("time", "T_rot", MetricKind::MaxRelErr);
    let t_tr_tau = m("collisions", "T_tr", MetricKind::MaxRelErr);
    let tau = m("time", "collisions", MetricKind::FinalRelErr);
    let z = paired(&r, |e| e.z_mean);
    println!(
        "T_tr {t_tr}, T_rot {t_rot}, T_tr(tau) {t_tr_tau}, collisions {tau}, Z DEM - ED {z:?}"
    );
    // Both engines start from the same states, but the trajectories
    // decorrelate within a few collisions: what is left is the statistical
    // spread of 4 x 200 disks, 2 to 3 % for the ensemble-mean T_tr at a
    // sample. Measured: 2.3 % in time, 1.0 % against collisions; bound 7 %.
    assert!(t_tr < 0.07 && t_tr_tau < 0.07, "T_tr: {t_tr}, {t_tr_tau}");
    // T_rot, one degree of freedom, fluctuates twice as much (relative
    // errors against at least 0.05 T0): measured 6.4 %; bound 15 %.
    assert!(t_rot < 0.15, "T_rot: {t_rot}");
    // Collisions per particle by the end: measured 0.5 % apart; the soft
    // disks' smaller effective diameter (overlaps ~ u t_c / pi, 0.4 % of
    // sigma) lowers the rate by ~1 %, the spread of the count is ~2 %;
    // bound 5 %.
    assert!(tau < 0.05, "collisions: {tau}");
    // Z = P / (n T_tr): collision virial (ED) against contact virial
    // (DEM), paired over the seeds: measured +0.0001 +- 0.0135. The soft
    // contact shortens the branch vector and the effective diameter by
    // ~0.3 %, which lowers Z - 1 = 0.7 by ~1 %, 0.007; bound 0.05, almost
    // four standard errors.
    assert!(z.0.abs() < 0.05, "Z DEM - ED: {z:?}");
}

#[test]
fn long_soft_contacts_lower_the_pressure_of_a_dense_gas() {
    // Expected discrepancy: at area fraction 0.45 an elastic gas collides
    // every ~0.2 ms; a DEM contact of 1e-4 s then overlaps by
    // u t_c / pi ~ 4 % of a diameter and often meets a third disk. The soft
    // disks behave as smaller ones: Z = P / (n T_tr), very steep in the
    // diameter at this density (d ln(Z - 1) / d ln sigma ~ 5), drops. It
    // must drop clearly, and less at the default t_c = 1e-5 s: if a long
    // contact ever stops lowering the pressure, either engine's pressure
    // has changed.
    let base = CoolingParams {
        n: 200,
        phi: 0.45,
        eps: 1.0,
        mu: 0.0,
        beta0: -1.0,
        t_end_ms: 10.0,
        ..CoolingParams::default()
    };
    let long = cooling::run(
        &CoolingParams {
            dem_t_c_s: 1e-4,
            ..base.clone()
        },
        &(),
    )
    .unwrap();
    let short = cooling::run(&base, &()).unwrap();
    let d_long = paired(&long, |e| e.z_mean);
    let d_short = paired(&short, |e| e.z_mean);
    println!(
        "ED Z {} (Henderson {}); DEM - ED: t_c = 1e-4 s {d_long:?}, 1e-5 s {d_short:?}",
        long.ed.z_mean,
        theory::pressure_factor(0.45, 1.0)
    );
    // Measured: -0.441 +- 0.041 (13 % of Z = 3.38); the smaller-disk
    // estimate above gives -12 %. The floor, -0.25, is five standard errors
    // above the measured value and still far outside the spread of an
    // agreeing pair (0.03).
    assert!(d_long.0 < -0.25, "t_c = 1e-4 s: {d_long:?}");
    // At 1e-5 s: measured -0.105 +- 0.028. The deficit must shrink with
    // t_c: by at least a factor 2 (measured 4.2; linear in t_c would be
    // 10, the fit to the smaller-disk estimate gives 3 to 10).
    assert!(d_long.0 < 2.0 * d_short.0, "{d_long:?} vs {d_short:?}");
}
