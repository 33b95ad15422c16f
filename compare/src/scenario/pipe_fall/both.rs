//! `engine = both`: the same pipe in the event-driven engine and in the
//! soft-sphere reference, side by side (`docs/pipe-fall.md`, "The pipe in
//! the DEM"). Each engine writes its own outputs into `OUT/ed` and
//! `OUT/dem`; their macroscopic time series go through the comparison
//! harness into `OUT` (`fall.csv`, one plot per observable with both
//! curves, `metrics.csv`: the DEM against the ED reference).

use super::params::EngineKind;
use super::{run, PipeFallParams, PipeFallResult};
use crate::error::CompareError;
use crate::harness::{Comparison, Curve, Observable, Series, Source};
use crate::output::read_csv;
use crate::scenario::Progress;
use std::path::Path;

/// The observables compared: (table, column, name, unit, about).
const OBSERVABLES: [(&str, &str, &str, &str, &str); 8] = [
    (
        "centre.csv",
        "lag_mm",
        "com_lag",
        "mm",
        "centre of mass behind free fall",
    ),
    (
        "centre.csv",
        "vy_wall_m_s",
        "vy_wall",
        "m/s",
        "mean v_y of the wall layer",
    ),
    (
        "centre.csv",
        "vy_centre_m_s",
        "vy_centre",
        "m/s",
        "mean v_y of the centre layer",
    ),
    (
        "pile.csv",
        "phi_core",
        "phi_core",
        "",
        "packing fraction of the pile's core",
    ),
    (
        "energy.csv",
        "e_diss_J_m",
        "e_diss",
        "J/m",
        "energy dissipated since t = 0",
    ),
    (
        "energy.csv",
        "activity_mean",
        "activity",
        "",
        "mean collisions (ED) or contact starts (DEM) per disk in the last window",
    ),
    (
        "pile.csv",
        "cracks",
        "cracks",
        "",
        "clear-gap cracks present",
    ),
    ("pile.csv", "bands", "bands", "", "dilution bands present"),
];

/// Runs `p` in both engines (in parallel, the event-driven one on a thread
/// of its own) and compares them; writes everything under `out`.
pub fn run_both(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
) -> Result<Comparison, CompareError> {
    let with = |engine| PipeFallParams {
        engine,
        ..p.clone()
    };
    let (p_ed, p_dem) = (with(EngineKind::Ed), with(EngineKind::Dem));
    let (ed_dir, dem_dir) = (out.join("ed"), out.join("dem"));
    let (ed, dem) = std::thread::scope(|s| {
        let ed = s.spawn(|| run(&p_ed, &ed_dir, &()));
        let dem = run(&p_dem, &dem_dir, progress);
        (
            ed.join()
                .unwrap_or_else(|_| Err(CompareError::Inconsistent("the ED run panicked".into()))),
            dem,
        )
    });
    let (ed, dem) = (ed?, dem?);
    let mut c = Comparison::new("pipe-fall", p.to_toml()?);
    let mut series = Series::new(
        "fall",
        "the pipe's fall in both engines against time",
        "t",
        "ms",
    );
    for (table, column, name, unit, about) in OBSERVABLES {
        let curve = |dir: &Path, source| -> Result<Curve, CompareError> {
            let t = read_csv(&dir.join(table))?;
            let missing = || CompareError::Inconsistent(format!("{table} has no {column}"));
            let x = t.numbers("t_ms").ok_or_else(missing)?;
            let y = t.numbers(column).ok_or_else(missing)?;
            Ok(Curve::new(source, x, y))
        };
        series.add(
            Observable::new(name, unit, about)
                .with(curve(&ed_dir, Source::Ed)?)
                .with(curve(&dem_dir, Source::Dem)?),
        );
    }
    c.add_series(series);
    c.compare(Source::Dem, Source::Ed);
    c.fields = fields(&ed, &dem);
    c.text = text(&ed, &dem);
    c.wall_s = ed.wall_s.max(dem.wall_s);
    c.write_outputs(out)?;
    Ok(c)
}

/// The ED run's summary fields, then the DEM run's with a `dem_` prefix.
fn fields(ed: &PipeFallResult, dem: &PipeFallResult) -> Vec<(String, String)> {
    let mut f = ed.summary().fields;
    f.extend(
        dem.summary()
            .fields
            .into_iter()
            .map(|(k, v)| (format!("dem_{k}"), v)),
    );
    f
}

/// Both runs' summary lines, each headed by its engine.
fn text(ed: &PipeFallResult, dem: &PipeFallResult) -> Vec<String> {
    let mut t = vec!["event-driven engine (outputs in ed/):".to_string()];
    t.extend(ed.summary().text.into_iter().map(|l| format!("  {l}")));
    t.push(format!(
        "soft-sphere reference, dem_t_c = {} s (outputs in dem/):",
        dem.params.dem_t_c_s
    ));
    t.extend(dem.summary().text.into_iter().map(|l| format!("  {l}")));
    t
}
