//! Parameter sweeps: the Cartesian product of `--grid key=v1,v2,...` axes
//! over a base of `--set` values, run in parallel (rayon, one run per
//! thread), one output folder per point and a summary table.
//!
//! Points are numbered in row-major order, the first axis slowest. Each
//! run is single-threaded and deterministic, and results are collected by
//! point number, so `summary.csv` is the same for any number of threads.
//! A point that fails (a collapse, say) gets its error message in the
//! `status` column; the others still run.
//!
//! **Job arrays** (a study larger than one machine): the same grid can be
//! run one point ([`Selection::Point`]) or one share ([`Selection::Shard`],
//! every `n`-th point from `k`) per job, all into one folder, and
//! [`merge`] then builds the summary. Every sweep writes its definition,
//! `sweep.toml` (scenario, base settings, axes), and beside each point's
//! outputs its result, `NNN_.../sweep_point.toml` (status and summary
//! fields); the summary is built from those records whether the points
//! ran in one process or in many, so a merged `summary.csv` is byte for
//! byte the one a single sweep writes. Jobs of different grids cannot
//! share a folder: a `sweep.toml` that differs is refused. Nothing here
//! schedules: the cluster's own array mechanism, or GNU parallel, runs
//! the jobs (`docs/sweeps.md`).

use crate::error::CompareError;
use crate::output::{create_dir, write_atomic, CsvOut, OutputLock};
use crate::params::split_assignment;
use crate::scenario::{RunOptions, Scenario, Summary};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The most points a grid may have: beyond it, the grid is refused before
/// anything runs (a million runs is far beyond one machine, and already a
/// summary of a million rows).
pub const MAX_POINTS: usize = 1_000_000;

/// The sweep's definition file in its folder.
pub const SPEC_FILE: &str = "sweep.toml";

/// A point's result file in its folder.
pub const POINT_FILE: &str = "sweep_point.toml";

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

/// The number of points of the grid, refused above [`MAX_POINTS`] (and
/// before it overflows), with the key of the axis that crossed it.
pub fn count(axes: &[Axis]) -> Result<usize, CompareError> {
    let mut n: usize = 1;
    for a in axes {
        n = n
            .checked_mul(a.values.len())
            .filter(|&n| n <= MAX_POINTS)
            .ok_or_else(|| CompareError::BadValue {
                key: format!("--grid {}", a.key),
                value: format!("{} values", a.values.len()),
                expected: format!(
                    "a grid of at most {MAX_POINTS} points (the axes' value counts multiply)"
                ),
            })?;
    }
    Ok(n)
}

/// Point `index` of the grid (row-major, the first axis slowest): the
/// `(key, value)` settings of its axes.
pub fn point(axes: &[Axis], index: usize) -> Vec<(String, String)> {
    let mut rest = index;
    let mut out = vec![(String::new(), String::new()); axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        let m = a.values.len();
        out[k] = (a.key.clone(), a.values[rest % m].clone());
        rest /= m;
    }
    out
}

/// The grid's points: for each, the `(key, value)` settings of its axes.
pub fn points(axes: &[Axis]) -> Vec<Vec<(String, String)>> {
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    (0..n).map(|k| point(axes, k)).collect()
}

/// Refuses a key given twice among the axes, or both as an axis and in
/// the base settings: one of the values would silently win while the
/// folder names and the summary said the other.
pub fn check_keys(base: &[(String, String)], axes: &[Axis]) -> Result<(), CompareError> {
    for (k, a) in axes.iter().enumerate() {
        if axes[..k].iter().any(|b| b.key == a.key) {
            return Err(CompareError::BadValue {
                key: format!("--grid {}", a.key),
                value: "given twice".into(),
                expected: "each key on one --grid axis (list all its values there)".into(),
            });
        }
        if base.iter().any(|(key, _)| *key == a.key) {
            return Err(CompareError::BadValue {
                key: format!("--grid {}", a.key),
                value: "also given with --set".into(),
                expected: "a key either on a --grid axis or in --set, not both".into(),
            });
        }
    }
    Ok(())
}

/// Which points of the grid a process runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    /// Every point, then the summary.
    All,
    /// Point `i` alone (`--point I`).
    Point(usize),
    /// Share `k` of `n` (`--shard K/N`, `0 <= k < n`): the points `k`,
    /// `k + n`, `k + 2n`, ... (interleaved, so that neighbouring points,
    /// often of similar cost, go to different jobs).
    Shard {
        /// This share, from 0.
        k: usize,
        /// The number of shares.
        n: usize,
    },
}

impl Selection {
    /// Parses `--shard K/N`.
    pub fn parse_shard(arg: &str) -> Result<Self, CompareError> {
        let bad = || CompareError::Malformed {
            arg: format!("--shard {arg}"),
            expected: "K/N with whole numbers 0 <= K < N (share K of N, from 0)",
        };
        let (k, n) = arg.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Self::Shard { k, n })
    }

    /// The selected point numbers of a grid of `total` points, refusing a
    /// point beyond it.
    pub fn indices(self, total: usize) -> Result<Vec<usize>, CompareError> {
        match self {
            Self::All => Ok((0..total).collect()),
            Self::Point(i) if i < total => Ok(vec![i]),
            Self::Point(i) => Err(CompareError::BadValue {
                key: "--point".into(),
                value: i.to_string(),
                expected: format!(
                    "a point of the grid, 0 to {} (`--list` prints them)",
                    total - 1
                ),
            }),
            Self::Shard { k, n } => Ok((k..total).step_by(n).collect()),
        }
    }
}

/// A sweep's definition, as `sweep.toml` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The scenario's name.
    pub scenario: String,
    /// The base `--set` settings, `[key, value]` in order.
    pub set: Vec<(String, String)>,
    /// The axes, in order.
    pub axis: Vec<SpecAxis>,
}

/// One axis in `sweep.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecAxis {
    /// The key.
    pub key: String,
    /// Its values, as given.
    pub values: Vec<String>,
}

impl SweepSpec {
    fn new(scenario: &dyn Scenario, base: &[(String, String)], axes: &[Axis]) -> Self {
        Self {
            scenario: scenario.name().into(),
            set: base.to_vec(),
            axis: axes
                .iter()
                .map(|a| SpecAxis {
                    key: a.key.clone(),
                    values: a.values.clone(),
                })
                .collect(),
        }
    }

    /// The axes.
    pub fn axes(&self) -> Vec<Axis> {
        self.axis
            .iter()
            .map(|a| Axis {
                key: a.key.clone(),
                values: a.values.clone(),
            })
            .collect()
    }

    /// Reads `dir/sweep.toml`.
    pub fn read(dir: &Path) -> Result<Self, CompareError> {
        let path = dir.join(SPEC_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| CompareError::io(&path, e))?;
        toml::from_str(&text).map_err(|e| CompareError::ScenarioFile {
            path,
            message: format!(
                "not a sweep definition ({}); expected the sweep.toml a sweep writes",
                e.message()
            ),
        })
    }

    /// Writes `dir/sweep.toml`, or checks that the one there is this one.
    fn write_or_check(&self, dir: &Path) -> Result<(), CompareError> {
        let text = toml::to_string(self).map_err(|e| CompareError::Toml(e.to_string()))?;
        let path = dir.join(SPEC_FILE);
        match std::fs::read_to_string(&path) {
            Ok(old) if old == text => Ok(()),
            Ok(_) => Err(CompareError::Inconsistent(format!(
                "{} holds another sweep (a different scenario, --set or --grid); expected the same sweep in one folder, or another --out",
                path.display()
            ))),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                write_atomic(&path, text.as_bytes())
            }
            Err(e) => Err(CompareError::io(&path, e)),
        }
    }
}

/// A point's result, as its `sweep_point.toml` holds it: deterministic,
/// like every output but `timing.toml` (no wall time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointRecord {
    /// The point's number.
    pub point: usize,
    /// `ok`, or the run's error message.
    pub status: String,
    /// The summary fields `[name, value]` of a run that ended well.
    pub fields: Vec<(String, String)>,
}

impl PointRecord {
    fn of(point: usize, r: &Result<Summary, CompareError>) -> Self {
        match r {
            Ok(s) => Self {
                point,
                status: "ok".into(),
                fields: s.fields.clone(),
            },
            Err(e) => Self {
                point,
                status: e.to_string(),
                fields: Vec::new(),
            },
        }
    }

    fn write(&self, folder: &Path) -> Result<(), CompareError> {
        create_dir(folder)?;
        let text = toml::to_string(self).map_err(|e| CompareError::Toml(e.to_string()))?;
        write_atomic(&folder.join(POINT_FILE), text.as_bytes())
    }

    /// Reads a point's record; `None` when the point has not finished.
    fn read(folder: &Path) -> Result<Option<Self>, CompareError> {
        let path = folder.join(POINT_FILE);
        match std::fs::read_to_string(&path) {
            Ok(text) => toml::from_str(&text)
                .map(Some)
                .map_err(|e| CompareError::ScenarioFile {
                    path,
                    message: format!("not a sweep point's result ({})", e.message()),
                }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(CompareError::io(&path, e)),
        }
    }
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
    /// Points in the grid.
    pub points: usize,
    /// Points this process ran.
    pub ran: usize,
    /// Points that failed, with their message.
    pub failed: Vec<(usize, String)>,
    /// Points without a result ([`merge`] only).
    pub missing: Vec<usize>,
    /// The summary table's path, when one was written (a whole sweep, or
    /// a merge).
    pub summary: Option<PathBuf>,
    /// Total wall time of this process's runs (sum over points), s; 0 for
    /// a merge, which runs nothing.
    pub run_wall_s: f64,
}

/// The grid's points as `compare sweep --list` prints them: one line per
/// point, its number, folder and settings.
pub fn list(axes: &[Axis]) -> Result<Vec<String>, CompareError> {
    let n = count(axes)?;
    Ok((0..n)
        .map(|k| {
            let p = point(axes, k);
            let settings: Vec<String> = p.iter().map(|(k, v)| format!("{k}={v}")).collect();
            format!("{k}\t{}\t{}", folder_name(k, &p), settings.join(" "))
        })
        .collect())
}

/// Runs the points `select` picks of the sweep of `axes` over `base`, each
/// in `out/NNN_key=value...`, with `threads` worker threads (`None`: all
/// cores); `done` is called (from any thread) after each point. Writes
/// `sweep.toml` and each point's `sweep_point.toml`, and for
/// [`Selection::All`] the summary.
pub fn run_sweep(
    scenario: &dyn Scenario,
    base: &[(String, String)],
    axes: &[Axis],
    out: &Path,
    threads: Option<usize>,
    select: Selection,
    done: &(dyn Fn(usize) + Sync),
) -> Result<SweepReport, CompareError> {
    check_keys(base, axes)?;
    let total = count(axes)?;
    let chosen = select.indices(total)?;
    // Configure every point before running any: a typo fails at once.
    let configured = chosen
        .iter()
        .map(|&k| {
            let mut s = base.to_vec();
            s.extend(point(axes, k));
            scenario.configure(&s)
        })
        .collect::<Result<Vec<_>, _>>()?;
    create_dir(out)?;
    let spec = SweepSpec::new(scenario, base, axes);
    spec.write_or_check(out)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| {
        CompareError::Inconsistent(format!("cannot start {threads:?} threads: {e}"))
    })?;
    let records: Vec<Result<(PointRecord, f64), CompareError>> = pool.install(|| {
        chosen
            .par_iter()
            .zip(&configured)
            .map(|(&k, cfg)| {
                let p = point(axes, k);
                let folder = out.join(folder_name(k, &p));
                // One run per folder: two jobs given the same point (a
                // requeue overlapping its first attempt) do not interleave.
                let _lock = match OutputLock::acquire(&folder) {
                    Ok(l) => l,
                    Err(e) => {
                        done(k);
                        return Err(e);
                    }
                };
                // A panic inside one point's run (a failed assertion) is that
                // point's failure; the other points go on.
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    cfg.run(&folder, &(), &RunOptions::default())
                        .map(|c| c.summary())
                }))
                .unwrap_or_else(|payload| Err(CompareError::panicked(payload.as_ref())));
                let wall = r.as_ref().map_or(0.0, |s| s.wall_s);
                let rec = PointRecord::of(k, &r);
                let written = rec.write(&folder).map(|()| (rec, wall));
                done(k);
                written
            })
            .collect()
    });
    let (records, walls): (Vec<PointRecord>, Vec<f64>) = records
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    let failed: Vec<(usize, String)> = records
        .iter()
        .filter(|r| r.status != "ok")
        .map(|r| (r.point, r.status.clone()))
        .collect();
    let run_wall_s = walls.iter().sum();
    let summary = if select == Selection::All {
        let all: Vec<Option<PointRecord>> = records.into_iter().map(Some).collect();
        Some(write_summary(scenario, &spec, &all, out)?)
    } else {
        None
    };
    Ok(SweepReport {
        points: total,
        ran: chosen.len(),
        failed,
        missing: Vec::new(),
        summary,
        run_wall_s,
    })
}

/// Builds `dir/summary.csv` from the records of the points that have
/// finished (`compare sweep merge DIR`), whichever processes ran them;
/// points without a record are listed as `missing`.
pub fn merge(dir: &Path) -> Result<SweepReport, CompareError> {
    let spec = SweepSpec::read(dir)?;
    let scenario = crate::scenario::find(&spec.scenario)?;
    let axes = spec.axes();
    let total = count(&axes)?;
    let mut records = Vec::with_capacity(total);
    for k in 0..total {
        let folder = dir.join(folder_name(k, &point(&axes, k)));
        let rec = PointRecord::read(&folder)?;
        if let Some(r) = &rec {
            if r.point != k {
                return Err(CompareError::Inconsistent(format!(
                    "{} says point {}, expected {k}",
                    folder.join(POINT_FILE).display(),
                    r.point
                )));
            }
        }
        records.push(rec);
    }
    let summary = write_summary(scenario.as_ref(), &spec, &records, dir)?;
    let flat: Vec<&PointRecord> = records.iter().flatten().collect();
    Ok(SweepReport {
        points: total,
        ran: 0,
        failed: flat
            .iter()
            .filter(|r| r.status != "ok")
            .map(|r| (r.point, r.status.clone()))
            .collect(),
        missing: (0..total).filter(|&k| records[k].is_none()).collect(),
        summary: Some(summary),
        run_wall_s: 0.0,
    })
}

/// Writes `out/summary.csv`: one row per point, in order, from its record
/// (`None`: status `missing`, no fields).
fn write_summary(
    scenario: &dyn Scenario,
    spec: &SweepSpec,
    records: &[Option<PointRecord>],
    out: &Path,
) -> Result<PathBuf, CompareError> {
    let axes = spec.axes();
    let summary_fields: Vec<String> = records
        .iter()
        .flatten()
        .find(|r| r.status == "ok")
        .map(|r| r.fields.iter().map(|f| f.0.clone()).collect())
        .unwrap_or_default();
    let mut header: Vec<String> = vec!["point".into(), "folder".into()];
    header.extend(axes.iter().map(|a| a.key.clone()));
    header.push("status".into());
    header.extend(summary_fields.iter().cloned());
    // The header carries the base parameters (resolved, seed included) and
    // the grid; each row adds its grid values, and each point's folder has
    // its own complete params.toml.
    let mut grid = toml::Table::new();
    for a in &axes {
        grid.insert(
            a.key.clone(),
            toml::Value::Array(a.values.iter().cloned().map(toml::Value::String).collect()),
        );
    }
    let mut grid_doc = toml::Table::new();
    grid_doc.insert("grid".into(), toml::Value::Table(grid));
    let base_toml = format!(
        "{}\n{}",
        scenario.configure(&spec.set)?.to_toml()?,
        toml::to_string(&grid_doc).map_err(|e| CompareError::Toml(e.to_string()))?
    );
    let path = out.join("summary.csv");
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut w = CsvOut::create(out, "summary.csv", &base_toml, &hdr)?;
    for (k, r) in records.iter().enumerate() {
        let p = point(&axes, k);
        let mut row = vec![k.to_string(), folder_name(k, &p)];
        row.extend(p.iter().map(|(_, v)| v.clone()));
        match r {
            Some(r) if r.status == "ok" => {
                row.push("ok".into());
                row.extend(r.fields.iter().map(|f| f.1.clone()));
            }
            Some(r) => {
                row.push(r.status.clone());
                row.extend(summary_fields.iter().map(|_| String::new()));
            }
            None => {
                row.push("missing".into());
                row.extend(summary_fields.iter().map(|_| String::new()));
            }
        }
        w.row(&row)?;
    }
    w.finish()?;
    Ok(path)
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
    fn points_are_found_by_number_and_grids_are_bounded() {
        let a = parse_axis("a=1,2,3").unwrap();
        let b = parse_axis("b=x,y").unwrap();
        let all = points(&[a.clone(), b.clone()]);
        for (k, p) in all.iter().enumerate() {
            assert_eq!(&point(&[a.clone(), b.clone()], k), p);
        }
        assert_eq!(count(&[a.clone(), b.clone()]).unwrap(), 6);
        // 10^9 points (1000^3) are refused before anything is allocated,
        // naming the axis that crossed the bound; so is an overflow.
        let big = |k: &str| Axis {
            key: k.into(),
            values: (0..1000).map(|v| v.to_string()).collect(),
        };
        let e = count(&[big("x"), big("y"), big("z")]).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("'--grid z'"), "{e}");
        assert!(e.to_string().contains("at most 1000000 points"), "{e}");
        let wide = Axis {
            key: "w".into(),
            values: vec![String::new(); 2],
        };
        let many: Vec<Axis> = (0..70).map(|_| wide.clone()).collect();
        assert!(count(&many).is_err());
        // Shards interleave and cover every point once.
        let mut seen: Vec<usize> = (0..3)
            .flat_map(|k| Selection::Shard { k, n: 3 }.indices(7).unwrap())
            .collect();
        seen.sort();
        assert_eq!(seen, (0..7).collect::<Vec<_>>());
        assert_eq!(Selection::Shard { k: 1, n: 3 }.indices(7).unwrap(), [1, 4]);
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
