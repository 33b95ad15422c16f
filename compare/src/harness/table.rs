//! The side-by-side terminal table of a comparison's series and metrics
//! (`Comparison::table` shows it): per series, the
//! value of each observable from each source at one x (the last point of
//! each curve by default, or a chosen x by interpolation), then each
//! computed discrepancy metric per compared pair of sources.

use super::metrics::{Metric, MetricKind};
use super::series::{Series, Source};

/// A number for a table cell: 6 significant digits, scientific outside
/// `[1e-3, 1e5)`; `-` for a missing value.
pub fn cell(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&x.abs()) {
        let digits = 5 - x.abs().log10().floor() as i32;
        format!("{:.*}", digits.max(0) as usize, x)
    } else {
        format!("{x:.4e}")
    }
}

fn pad(cols: &[String], widths: &[usize]) -> String {
    let mut line = String::new();
    for (k, (c, w)) in cols.iter().zip(widths).enumerate() {
        if k == 0 {
            line.push_str(&format!("{c:<w$}"));
        } else {
            line.push_str(&format!("  {c:>w$}"));
        }
    }
    line.trim_end().to_string()
}

fn layout(rows: &[Vec<String>]) -> Vec<String> {
    let n = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..n)
        .map(|k| {
            rows.iter()
                .filter_map(|r| r.get(k))
                .map(|c| c.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    rows.iter().map(|r| pad(r, &widths)).collect()
}

/// The table's lines for `series` and their `metrics`. `at`: the x at
/// which values are shown (in each series' x unit); `None` shows each
/// curve's last value.
pub fn render(series: &[Series], metrics: &[Metric], at: Option<f64>) -> Vec<String> {
    let mut lines = Vec::new();
    for s in series {
        let sources: Vec<Source> = Source::ALL
            .into_iter()
            .filter(|&src| s.observables.iter().any(|o| o.curve(src).is_some()))
            .collect();
        let head = match at {
            Some(x) => format!("{} = {} {}", s.x_name, cell(x), s.x_unit),
            None => "last point of each curve".into(),
        };
        lines.push(format!("{}: {} (values at {head})", s.name, s.about));
        let mut rows = vec![std::iter::once("observable".to_string())
            .chain(sources.iter().map(|src| src.name().to_string()))
            .collect::<Vec<_>>()];
        for o in &s.observables {
            let mut row = vec![o.label()];
            for &src in &sources {
                let v = o.curve(src).and_then(|cv| match at {
                    Some(x) => cv.at(x),
                    None => cv.last().map(|p| p.1),
                });
                row.push(v.map_or("-".into(), cell));
            }
            rows.push(row);
        }
        lines.extend(layout(&rows).into_iter().map(|l| format!("  {l}")));
        let ms: Vec<_> = metrics.iter().filter(|m| m.series == s.name).collect();
        if !ms.is_empty() {
            let mut rows = vec![std::iter::once("discrepancy".to_string())
                .chain(std::iter::once("vs".to_string()))
                .chain(MetricKind::ALL.iter().map(|k| k.name().to_string()))
                .collect::<Vec<_>>()];
            let mut seen: Vec<(String, Source, Source)> = Vec::new();
            for m in &ms {
                let key = (m.observable.clone(), m.source, m.reference);
                if seen.contains(&key) {
                    continue;
                }
                seen.push(key);
                let mut row = vec![
                    m.observable.clone(),
                    format!("{} vs {}", m.source, m.reference),
                ];
                for k in MetricKind::ALL {
                    let v = ms
                        .iter()
                        .find(|q| {
                            q.observable == m.observable
                                && q.source == m.source
                                && q.reference == m.reference
                                && q.kind == k
                        })
                        .map_or(f64::NAN, |q| q.value);
                    row.push(cell(v));
                }
                rows.push(row);
            }
            lines.extend(layout(&rows).into_iter().map(|l| format!("  {l}")));
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_short_and_keep_six_digits() {
        assert_eq!(cell(0.123456789), "0.123457");
        assert_eq!(cell(12.3456789), "12.3457");
        assert_eq!(cell(1.5e-7), "1.5000e-7");
        assert_eq!(cell(0.0), "0");
        assert_eq!(cell(f64::NAN), "-");
    }
}
