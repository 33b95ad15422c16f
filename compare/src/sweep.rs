//! Parameter sweeps: the Cartesian product of `--grid key=v1,v2,...` axes
//! over a base of `--set` values, run in parallel (rayon, one run per
//! thread), one output folder per point and a summary table.
//!
//! Points are numbered in row-major order, the first axis slowest. Each
//! run is single-threaded and deterministic, and results are collected by
//! point number, so `summary.csv` is the same for any number of threads.
//! A point that fails (a collapse, say) gets its error message in the
//! `status` column; the others still run.

use crate::error::CompareError;
use crate::output::{create_dir, CsvOut};
use crate::params::split_assignment;
use crate::scenario::{Scenario, Summary};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One axis of a grid: a key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter key.
    pub key: String,
    /// Its values, as given.
    pub values: Vec<String>,
}

/// Parses `key=v1,v2,...`.
pub fn parse_axis(arg: &str) -> Result<Axis, CompareError> {
    let (key, list) = split_assignment(arg).map_err(|_| CompareError::Malformed {
        arg: arg.into(),
        expected: "key=v1,v2,...",
    })?;
    let values: Vec<String> = list.split(',').map(|v| v.trim().to_string()).collect();
    if values.iter().any(|v| v.is_empty()) {
        return Err(CompareError::Malformed {
            arg: arg.into(),
            expected: "key=v1,v2,... without empty values",
        });
    }
    Ok(Axis { key, values })
}

/// The grid's points: for each, the `(key, value)` settings of its axes.
pub fn points(axes: &[Axis]) -> Vec<Vec<(String, String)>> {
    let mut pts: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for axis in axes {
        pts = pts
            .into_iter()
            .flat_map(|p| {
                axis.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((axis.key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    pts
}

/// A folder name for a point: `key=value` joined by `_`, with characters
/// other than letters, digits, `.`, `-`, `+` and `=` replaced by `-`.
pub fn folder_name(index: usize, point: &[(String, String)]) -> String {
    let body: Vec<String> = point.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let clean: String = body
        .join("_")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-+=".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect();
    format!("{index:03}_{clean}")
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// Points run.
    pub points: usize,
    /// Points that failed, with their message.
    pub failed: Vec<(usize, String)>,
    /// The summary table's path.
    pub summary: PathBuf,
    /// Total wall time of the runs (sum over points), s.
    pub run_wall_s: f64,
}

/// Runs the sweep: every point of `axes` over `base`, in `out/NNN_key=value...`,
/// with `threads` worker threads (`None`: all cores). `done` is called
/// (from any thread) after each point.
pub fn run_sweep(
    scenario: &dyn Scenario,
    base: &[(String, String)],
    axes: &[Axis],
    out: &Path,
    threads: Option<usize>,
    done: &(dyn Fn(usize) + Sync),
) -> Result<SweepReport, CompareError> {
    let pts = points(axes);
    // Validate every point before running any: a typo fails at once.
    for p in &pts {
        let mut s = base.to_vec();
        s.extend(p.iter().cloned());
        scenario.check(&s)?;
    }
    create_dir(out)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| {
        CompareError::Inconsistent(format!("cannot start {threads:?} threads: {e}"))
    })?;
    let results: Vec<Result<Summary, CompareError>> = pool.install(|| {
        pts.par_iter()
            .enumerate()
            .map(|(k, p)| {
                let mut s = base.to_vec();
                s.extend(p.iter().cloned());
                let r = scenario.run(&s, &out.join(folder_name(k, p)), &());
                done(k);
                r
            })
            .collect()
    });

    let summary_fields: Vec<String> = results
        .iter()
        .find_map(|r| r.as_ref().ok())
        .map(|s| s.fields.iter().map(|f| f.0.clone()).collect())
        .unwrap_or_default();
    let mut header: Vec<String> = vec!["point".into(), "folder".into()];
    header.extend(axes.iter().map(|a| a.key.clone()));
    header.push("status".into());
    header.extend(summary_fields.iter().cloned());
    // The header carries the base parameters (resolved, seed included) and
    // the grid; each row adds its grid values, and each point's folder has
    // its own complete params.toml.
    let mut grid = toml::Table::new();
    for a in axes {
        grid.insert(
            a.key.clone(),
            toml::Value::Array(a.values.iter().cloned().map(toml::Value::String).collect()),
        );
    }
    let mut grid_doc = toml::Table::new();
    grid_doc.insert("grid".into(), toml::Value::Table(grid));
    let base_toml = format!(
        "{}\n{}",
        scenario.resolved(base)?,
        toml::to_string(&grid_doc).map_err(|e| CompareError::Toml(e.to_string()))?
    );
    let path = out.join("summary.csv");
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut w = CsvOut::create(out, "summary.csv", &base_toml, &hdr)?;
    let mut failed = Vec::new();
    let mut wall = 0.0;
    for (k, (p, r)) in pts.iter().zip(&results).enumerate() {
        let mut row = vec![k.to_string(), folder_name(k, p)];
        row.extend(p.iter().map(|(_, v)| v.clone()));
        match r {
            Ok(s) => {
                wall += s.wall_s;
                row.push("ok".into());
                row.extend(s.fields.iter().map(|f| f.1.clone()));
            }
            Err(e) => {
                failed.push((k, e.to_string()));
                row.push(e.to_string());
                row.extend(summary_fields.iter().map(|_| String::new()));
            }
        }
        w.row(&row)?;
    }
    w.finish()?;
    Ok(SweepReport {
        points: pts.len(),
        failed,
        summary: path,
        run_wall_s: wall,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_multiply_in_row_major_order() {
        let a = parse_axis("eps=0.9,0.95").unwrap();
        let b = parse_axis("mu = 0.2, 1 ,5").unwrap();
        assert_eq!(b.values, vec!["0.2", "1", "5"]);
        let p = points(&[a, b]);
        assert_eq!(p.len(), 6);
        assert_eq!(
            p[0],
            vec![("eps".into(), "0.9".into()), ("mu".into(), "0.2".into())]
        );
        assert_eq!(
            p[1],
            vec![("eps".into(), "0.9".into()), ("mu".into(), "1".into())]
        );
        assert_eq!(
            p[5],
            vec![("eps".into(), "0.95".into()), ("mu".into(), "5".into())]
        );
        assert_eq!(points(&[]), vec![Vec::<(String, String)>::new()]);
    }

    #[test]
    fn malformed_axes_are_refused() {
        for bad in ["eps", "eps=", "eps=0.9,,1", "=1,2"] {
            let e = parse_axis(bad).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{bad}");
            assert!(e.to_string().contains("key=v1,v2"), "{e}");
        }
    }

    #[test]
    fn folder_names_are_safe() {
        let p = vec![
            ("t_c".to_string(), "1e-5".to_string()),
            ("grey".to_string(), "a/b c".to_string()),
        ];
        assert_eq!(folder_name(7, &p), "007_t_c=1e-5_grey=a-b-c");
    }
}
