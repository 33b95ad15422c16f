//! The `--set` table of the pipe-fall scenario (docs/pipe-fall.md,
//! "Parameters"), and the keys `params.toml` spells with their unit.

use super::kinds::QUEUE_WORDS;
use super::*;
use crate::params::groups::{self, material_fields, packing_fields, DemRole, EPS_ED, MU_BOUNDED};
use crate::params::{param, Access, Param, Range, Unit};
use scene::packing::PHI0_MAX;

const POSITIVE: Range = Range::left_open(0.0, f64::INFINITY);

/// The `--set` key of `key`: itself, or, for a parameter's name in
/// `params.toml` (the key with its unit appended, `d0_mm`, `t_c_s`,
/// `v_rms_m_s`), the key it names. Unknown keys come back unchanged, for
/// the table to refuse.
pub fn set_key<'a>(table: &[Param<PipeFallParams>], key: &'a str) -> &'a str {
    if table.iter().any(|q| q.key == key) {
        return key;
    }
    for q in table {
        let suffix = match q.unit {
            Unit::Mm => "_mm",
            Unit::Ms => "_ms",
            Unit::S => "_s",
            Unit::MPerS => "_m_s",
            _ => continue,
        };
        if key.strip_suffix(suffix) == Some(q.key) {
            return &key[..q.key.len()];
        }
    }
    key
}

/// The `--set` key of the parameter `key` names: by its key, a former
/// spelling or its name in `params.toml` ([`set_key`]).
pub fn param_key(table: &[Param<PipeFallParams>], key: &str) -> Option<&'static str> {
    crate::params::lookup(table, set_key(table, key)).map(|q| q.key)
}

/// The `--set` table of the pipe-fall scenario.
pub fn table() -> Vec<Param<PipeFallParams>> {
    use Access::*;
    let p = param::<PipeFallParams>;
    [
        groups::packing(
            scene::packing::MAX_DISKS,
            "seed of the packing's random numbers",
            packing_fields!(PipeFallParams),
        ),
        groups::materials(
            EPS_ED,
            MU_BOUNDED,
            material_fields!(PipeFallParams: eps, mu, beta0),
            material_fields!(PipeFallParams: eps_w, mu_w, beta0_w),
        ),
        vec![
        p(
            "t_end",
            Unit::Ms,
            "end of the run",
            F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e6)),
        ),
    ],
        vec![groups::ed_t_c(false, |p: &mut PipeFallParams| &mut p.t_c_s)
        .formerly(&["t_c", "t_c_s"])],
        vec![
        p(
            "sample",
            Unit::Ms,
            "interval between samples",
            F64(|p| &mut p.sample_ms, POSITIVE),
        ),
        p(
            "window",
            Unit::Ms,
            "activity window",
            F64(|p| &mut p.window_ms, POSITIVE),
        ),
        p(
            "grey",
            Unit::None,
            "grey interpolation of the Fig. 1 picture",
            Choice(
                |p, v| {
                    p.grey = v.parse()?;
                    Ok(())
                },
                vec!["log", "linear"],
            ),
        ),
        p(
            "px_per_mm",
            Unit::PxPerMm,
            "resolution of the Fig. 1 picture",
            F64(|p| &mut p.px_per_mm, Range::closed(1.0, 100.0)),
        ),
        p(
            "slice",
            Unit::Mm,
            "slice height of the packing-fraction profile",
            F64(|p| &mut p.slice_mm, POSITIVE),
        ),
        p(
            "column",
            Unit::Mm,
            "column width of the velocity profile and crack detector",
            F64(|p| &mut p.column_mm, POSITIVE),
        ),
        p(
            "crack_gap",
            Unit::Mm,
            "smallest clearance of a crack",
            F64(|p| &mut p.crack_gap_mm, POSITIVE),
        ),
        p(
            "crack_layers",
            Unit::None,
            "disk layers required above and below a crack",
            Count(|p| &mut p.crack_layers, 0, 1_000_000),
        ),
        p(
            "spin_tol",
            Unit::None,
            "neighbour tolerance of the spin correlation (relative)",
            F64(|p| &mut p.spin_tol, Range::closed(0.0, 1.0)),
        ),
        p(
            "queue",
            Unit::None,
            "event queue of the ED engine",
            Choice(
                |p, v| {
                    p.queue = parse_queue(v).ok_or_else(|| "a queue kind".to_string())?;
                    Ok(())
                },
                QUEUE_WORDS
                    .iter()
                    .copied()
                    .filter(|w| parse_queue(w).is_some())
                    .collect(),
            ),
        ),
        p(
            "search",
            Unit::None,
            "neighbour search of the ED engine: auto (lists for dense piles), cells, lists",
            Choice(
                |p, v| {
                    p.search = v.parse()?;
                    Ok(())
                },
                vec!["auto", "cells", "lists"],
            ),
        ),
        p(
            "wall",
            Unit::None,
            "side walls: flat, or rough (rows of immobile wall disks)",
            Choice(
                |p, v| {
                    p.wall = v.parse()?;
                    Ok(())
                },
                vec!["flat", "rough"],
            ),
        ),
        p(
            "wall_d",
            Unit::Mm,
            "mean diameter of the wall disks (rough walls)",
            F64(|p| &mut p.wall_d_mm, Range::closed(1e-3, 1e3)),
        ),
        p(
            "wall_spacing",
            Unit::Mm,
            "centre spacing of the wall disks along the wall (rough walls)",
            F64(|p| &mut p.wall_spacing_mm, Range::left_open(0.0, 1e5)),
        ),
        p(
            "wall_w0",
            Unit::Mm,
            "wall-disk diameters uniform in [wall_d - wall_w0, wall_d + wall_w0]",
            F64(|p| &mut p.wall_w0_mm, Range::closed(0.0, 1e3)),
        ),
        p(
            "wall_recess",
            Unit::Mm,
            "wall-disk centres this far behind the wall line (rough walls)",
            F64(|p| &mut p.wall_recess_mm, Range::closed(0.0, 1e3)),
        ),
        p(
            "wall_seed",
            Unit::None,
            "seed of the wall-disk diameters",
            Int(|p| &mut p.wall_seed, 0, crate::params::SEED_MAX),
        ),
        p(
            "phi0",
            Unit::None,
            "initial bulk packing fraction by vertical dilation (0: the relaxed pile)",
            F64(|p| &mut p.phi0, Range::closed(0.0, PHI0_MAX)),
        ),
        p(
            "prep",
            Unit::None,
            "preparation before t = 0: dynamic (elastic on the bottom until the stress is stationary) or geometric (the packing as built)",
            Choice(
                |p, v| {
                    p.prep = v.parse()?;
                    Ok(())
                },
                vec!["dynamic", "geometric"],
            ),
        ),
        p(
            "prep_window",
            Unit::Ms,
            "stationarity window of the dynamic preparation",
            F64(|p| &mut p.prep_window_ms, Range::closed(0.01, 1e4)),
        ),
        p(
            "prep_rescale",
            Unit::Ms,
            "velocity-rescaling interval of the dynamic preparation",
            F64(|p| &mut p.prep_rescale_ms, Range::closed(1e-3, 100.0)),
        ),
        p(
            "prep_max",
            Unit::Ms,
            "cap on the dynamic preparation's length",
            F64(|p| &mut p.prep_max_ms, Range::closed(0.01, 1e6)),
        ),
        p(
            "engine",
            Unit::None,
            "engine: ed (event-driven), dem (soft-sphere reference) or both (and their comparison)",
            Choice(
                |p, v| {
                    p.engine = v.parse()?;
                    Ok(())
                },
                vec!["ed", "dem", "both"],
            ),
        ),
    ],
        groups::dem_contact(DemRole::Piles, |p| &mut p.dem_t_c_s, |p| &mut p.dem_dt_fraction),
    ]
    .into_iter()
    .flatten()
    .collect()
}
