//! A sweep point whose run panics (a failed assertion) is that point's
//! failure, listed in the summary with the panic's message, and the
//! sweep's other points run to their end.

use compare::harness::Comparison;
use compare::scenario::{self, Configured, ParamInfo, Progress, RunOptions, Scenario};
use compare::sweep::{parse_axis, run_sweep, Selection};
use compare::CompareError;
use std::path::Path;

/// binary-collision, except that a run with `v_n = 2` panics.
struct Panicky(Box<dyn Scenario>);

/// A configured point of [`Panicky`]: binary-collision's, and whether its
/// run panics.
struct PanickyRun {
    inner: Box<dyn Configured>,
    panics: bool,
}

impl Configured for PanickyRun {
    fn to_toml(&self) -> Result<String, CompareError> {
        self.inner.to_toml()
    }
    fn run(
        &self,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        if self.panics {
            panic!("assertion failed in the test's scenario");
        }
        self.inner.run(out, progress, opts)
    }
}

impl Scenario for Panicky {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn about(&self) -> &'static str {
        self.0.about()
    }
    fn params(&self) -> Vec<ParamInfo> {
        self.0.params()
    }
    fn param_key(&self, key: &str) -> Option<&'static str> {
        self.0.param_key(key)
    }
    fn configure(
        &self,
        settings: &[(String, String)],
    ) -> Result<Box<dyn Configured>, CompareError> {
        Ok(Box::new(PanickyRun {
            inner: self.0.configure(settings)?,
            panics: settings.iter().any(|(k, v)| k == "v_n" && v == "2"),
        }))
    }
}

#[test]
fn a_panicking_point_is_reported_and_the_sweep_goes_on() {
    let s = Panicky(scenario::find("binary-collision").unwrap());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let base = vec![("n_psi".to_string(), "2".to_string())];
    let axes = vec![parse_axis("v_n=1,2,3").unwrap()];
    let r = run_sweep(&s, &base, &axes, &out, Some(1), Selection::All, &|_| {}).unwrap();
    assert_eq!(r.points, 3);
    assert_eq!(r.failed.len(), 1, "{:?}", r.failed);
    assert_eq!(r.failed[0].0, 1);
    assert!(
        r.failed[0]
            .1
            .contains("failed assertion (assertion failed in the test's scenario)"),
        "{}",
        r.failed[0].1
    );
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().filter(|l| !l.starts_with('#')).collect();
    // Header and one row per point: the first and last ran.
    assert_eq!(rows.len(), 4, "{summary}");
    assert!(rows[1].starts_with("0,000_v_n=1,1,ok,"), "{}", rows[1]);
    assert!(rows[2].contains("failed assertion"), "{}", rows[2]);
    assert!(rows[3].starts_with("2,002_v_n=3,3,ok,"), "{}", rows[3]);
}
