//! Regression tests of the short-fall scenario: a small polydisperse pile
//! (100 disks of d0 = 1 mm, w0 = 0.2 mm, in a pipe 5.2 mm wide) released
//! for 10 ms with the paper's Fig. 1 materials, in the event-driven engine
//! (TC model at 1e-8 s, inside the hard-disk limit) and the DEM reference
//! (spring-dashpot, t_c = 1e-5 s), over seeded realizations.
//!
//! The fall of one small pile is chaotic: the same seed run twice gives
//! the same bits, but ED and DEM trajectories part within milliseconds, so
//! the comparisons are of ensemble means, and the differences are paired
//! (both engines start every realization from the same state). Bounds
//! quote the measured values and their standard errors.

use compare::harness::{MetricKind, Source};
use compare::scenario::short_fall::{self, ShortFallParams, ShortFallRun};

/// `(mean, standard error)` of `f(DEM) - f(ED)` over the realizations.
fn paired(r: &ShortFallRun, f: impl Fn(&short_fall::EngineRun) -> f64) -> (f64, f64) {
    let d: Vec<f64> = r
        .realizations
        .iter()
        .map(|x| f(&x.dem) - f(&x.ed))
        .collect();
    short_fall::mean_sem(&d)
}

/// `(mean, standard error)` of `f(DEM) / f(ED)` over the realizations.
fn paired_ratio(r: &ShortFallRun, f: impl Fn(&short_fall::EngineRun) -> f64) -> (f64, f64) {
    let d: Vec<f64> = r
        .realizations
        .iter()
        .map(|x| f(&x.dem) / f(&x.ed))
        .collect();
    short_fall::mean_sem(&d)
}

/// Height of the centre of mass above the free fall at the end, mm.
fn lag_mm(e: &short_fall::EngineRun) -> f64 {
    let (a, b) = (&e.samples[0], e.samples.last().unwrap());
    let t = b.t;
    (b.y_cm - (a.y_cm + a.vy_cm * t - 0.5 * 9.81 * t * t)) * 1e3
}

/// Energy dissipated by the end, J/m.
fn e_diss(e: &short_fall::EngineRun) -> f64 {
    e.samples.last().unwrap().e_diss
}

#[test]
fn ed_and_dem_agree_on_the_falling_pile() {
    let p = ShortFallParams::default();
    assert_eq!((p.n, p.width_mm, p.t_end_ms, p.runs), (100, 5.2, 10.0, 8));
    let r = short_fall::run(&p, &()).unwrap();
    let c = r.comparison().unwrap();
    let m = |obs: &str, kind| {
        c.metric("time", obs, Source::Dem, Source::Ed, kind)
            .unwrap()
    };

    // The event-driven runs themselves: no overlap beyond round-off (the
    // packing's contact gap is 1e-12 relative; collisions keep pairs at
    // contact to ~1e-15), and the energy balance E_kin + E_pot + E_diss
    // closes to round-off of the energy in play (measured 9e-14; each of
    // ~4000 collisions per run is exact to 1e-16 of the pair's energy).
    for x in &r.realizations {
        assert!(
            x.ed_max_overlap_rel < 1e-9,
            "overlap {:e}",
            x.ed_max_overlap_rel
        );
        assert!(x.ed_balance_rel < 1e-10, "balance {:e}", x.ed_balance_rel);
        assert_eq!((x.ed.exits, x.dem.exits), (0, 0));
    }

    // Both piles lag behind the free fall (the walls, mu_w = 10, hold the
    // wall layer back): measured 0.092 +- 0.012 mm (ED) and 0.098 +- 0.014
    // mm (DEM) after a free fall of 0.49 mm. 0.03 mm is five standard
    // errors below either.
    let (lag_ed, lag_dem) = (
        short_fall::mean_sem(
            &r.realizations
                .iter()
                .map(|x| lag_mm(&x.ed))
                .collect::<Vec<_>>(),
        ),
        short_fall::mean_sem(
            &r.realizations
                .iter()
                .map(|x| lag_mm(&x.dem))
                .collect::<Vec<_>>(),
        ),
    );
    println!("lag ED {lag_ed:?}, DEM {lag_dem:?} mm");
    assert!(lag_ed.0 > 0.03 && lag_dem.0 > 0.03);

    // The lag agrees: DEM - ED = +0.0061 +- 0.0065 mm over the 8 paired
    // seeds (+0.0050 +- 0.0042 over 16). Bound 0.025 mm, four standard
    // errors, a quarter of the lag: a DEM that lagged like one with 1e-4 s
    // contacts (+0.022 mm, see below) would come close.
    let lag = paired(&r, lag_mm);
    println!("lag DEM - ED {lag:?} mm");
    assert!(lag.0.abs() < 0.025, "lag DEM - ED {lag:?}");

    // The dissipated energy agrees: DEM / ED = 0.955 +- 0.037 (1.007 +-
    // 0.046 over 16 seeds). Bound 20 %, five standard errors; the TC model
    // at the DEM's contact duration misses by a factor 2 (below).
    let diss = paired_ratio(&r, e_diss);
    println!("dissipation DEM / ED {diss:?}");
    assert!((diss.0 - 1.0).abs() < 0.2, "dissipation DEM / ED {diss:?}");

    // Mean curves over time (8 seeds). Velocities against the free-fall
    // speed at 10 ms, 0.098 m/s: centre of mass measured 1.7 %, centre
    // layer 1.5 %, wall layer 2.4 %, wall slip 4.3 % of it at worst (the
    // slip is the mean over the few disks touching a wall, ~15 per run,
    // so it is the noisiest). Bounds: 6 % for the bulk velocities, 12 %
    // for the slip, about three times the measured values (the seeds'
    // spread of a velocity at one sample is a few per cent of it).
    for obs in ["vy_com", "vy_centre", "vy_wall"] {
        let e = m(obs, MetricKind::MaxRelErr);
        assert!(e < 0.06, "{obs}: {e}");
    }
    let slip = m("slip", MetricKind::MaxRelErr);
    assert!(slip < 0.12, "slip: {slip}");
    // Energies against the energy in play at the end (kinetic plus
    // dissipated, ED): translational 1.1 %, rotational 0.34 %, dissipated
    // 1.2 %; bounds 5 %.
    for obs in ["E_tr", "E_rot", "E_diss"] {
        let e = m(obs, MetricKind::MaxRelErr);
        assert!(e < 0.05, "{obs}: {e}");
    }
    // The packing: core fraction 0.777 in both, largest difference 5.6e-4;
    // the profile's mean absolute difference over the occupied 1 mm slices
    // at the end, 0.0028 (one disk in a slice is 0.15). Bounds 0.01 and
    // 0.02, a few times the measured values and far below what a slice
    // gains or loses when one disk moves in or out.
    let core = m("phi_core", MetricKind::MaxAbsErr);
    assert!(core < 0.01, "phi_core: {core}");
    let prof = *r.profile_difference().last().unwrap();
    assert!(prof < 0.02, "profile: {prof}");
}

#[test]
fn collisions_are_counted_differently_in_a_dense_pile() {
    // Expected discrepancy: in the dense pile a hard disk rattles between
    // its neighbours, many collisions in a row, where the soft disk stays
    // in one contact that the DEM counts once. Measured over these 4 seeds:
    // 95.0 ED collisions per particle against 79.1 DEM contacts (ratio
    // 1.20; 80.8 against 66.2 over 8 seeds). Floor 1.1: if the
    // counts ever agree in the pile, one engine has changed how it counts.
    let p = ShortFallParams {
        runs: 4,
        ..ShortFallParams::default()
    };
    let r = short_fall::run(&p, &()).unwrap();
    let (ed, dem) = (
        r.ed.samples.last().unwrap().collisions,
        r.dem.samples.last().unwrap().collisions,
    );
    println!("collisions per particle: ED {ed}, DEM {dem}");
    assert!(ed > 1.1 * dem, "ED {ed}, DEM {dem}");
}

#[test]
fn tc_model_at_the_dem_contact_duration_halves_the_dissipation() {
    // Expected discrepancy: the TC model's t_c is not a DEM contact
    // duration. With t_c = 1e-5 s in the event-driven engine too, every
    // collision within 10 us of a partner's previous one is elastic and
    // smooth, and the most active disks of the dense pile collide every few
    // microseconds, so the ED pile dissipates half what the DEM pile does,
    // whose contacts of the same duration dissipate throughout. Measured
    // (these 8 seeds): DEM / ED = 1.93 +- 0.12, lag DEM - ED +0.048 +- 0.012
    // mm (1.99 +- 0.13 and +0.043 +- 0.007 over 16): the elastic collisions
    // also spare the wall layer. Floors: 1.5 and 0.02 mm, more than three
    // and two standard errors below; with the default t_c = 1e-8 s the
    // same numbers are 0.96 and +0.006 mm.
    let p = ShortFallParams {
        ed_t_c_s: 1e-5,
        ..ShortFallParams::default()
    };
    let r = short_fall::run(&p, &()).unwrap();
    let diss = paired_ratio(&r, e_diss);
    let lag = paired(&r, lag_mm);
    println!("TC at 1e-5 s: dissipation DEM / ED {diss:?}, lag DEM - ED {lag:?} mm");
    assert!(diss.0 > 1.5, "dissipation DEM / ED {diss:?}");
    assert!(lag.0 > 0.02, "lag DEM - ED {lag:?}");
}

#[test]
fn long_dem_contacts_hold_the_pile_back() {
    // Expected discrepancy: DEM contacts of 1e-4 s (half the time between
    // a particle's collisions in this pile) last long enough that the wall
    // friction, mu_w = 10, acts on a disk for longer: the DEM pile lags
    // the hard-disk one by +0.0216 +- 0.0052 mm (16 seeds; +0.0138 +-
    // 0.0049 at 3e-5 s, +0.0050 +- 0.0042 at 1e-5 s: it shrinks with t_c).
    // Floor 0.008 mm, 2.6 standard errors below the measured value.
    let p = ShortFallParams {
        runs: 16,
        dem_t_c_s: 1e-4,
        ..ShortFallParams::default()
    };
    let r = short_fall::run(&p, &()).unwrap();
    let lag = paired(&r, lag_mm);
    println!("DEM t_c = 1e-4 s: lag DEM - ED {lag:?} mm");
    assert!(lag.0 > 0.008, "lag DEM - ED {lag:?}");
}

#[test]
#[ignore = "about 15 s of DEM on two cores; run with --ignored"]
fn dem_lag_shrinks_with_the_contact_duration() {
    // The same paired lag at four DEM contact durations, 16 seeds each:
    // hard-disk behaviour is the limit t_c -> 0 (docs/model.md section 6), so
    // the excess lag of the soft pile must fall from 1e-4 s to 3e-6 s.
    let lag = |t_c: f64| {
        let p = ShortFallParams {
            runs: 16,
            dem_t_c_s: t_c,
            ..ShortFallParams::default()
        };
        paired(&short_fall::run(&p, &()).unwrap(), lag_mm)
    };
    let l: Vec<(f64, f64)> = [1e-4, 3e-5, 1e-5, 3e-6].into_iter().map(lag).collect();
    println!("lag DEM - ED at t_c = 1e-4, 3e-5, 1e-5, 3e-6 s: {l:?}");
    // Measured: +0.0216 +- 0.0052, +0.0138 +- 0.0049, +0.0050 +- 0.0042
    // and +0.0020 +- 0.0028 mm: it falls monotonically and ends within one
    // standard error of zero. Asserted: a fall of at least 0.008 mm (about
    // three standard errors) and an end within two standard errors plus
    // 0.005 mm (the seeds' spread of a single run's lag) of zero.
    assert!(l[0].0 > l[3].0 + 0.008, "{l:?}");
    assert!(l[3].0.abs() < 2.0 * l[3].1 + 0.005, "{l:?}");
}
