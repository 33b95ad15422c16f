//! Tick positions and their labels, linear and logarithmic, and the
//! Unicode spelling of labels (the style of every figure, `super`).

/// Replaces the ASCII spellings of Greek letters and units in a label by
/// their symbols: `psi` -> ψ, `beta` -> β, `eps` -> ε, `us` -> µs, `deg`
/// -> °, ... Only whole words (runs of ASCII letters) are replaced, so
/// `eps_eff` becomes `ε_eff` and `status` stays.
pub fn pretty(s: &str) -> String {
    fn symbol(word: &str) -> Option<&'static str> {
        Some(match word {
            "alpha" => "α",
            "beta" => "β",
            "gamma" => "γ",
            "delta" => "δ",
            "eps" | "epsilon" => "ε",
            "theta" => "θ",
            "mu" => "μ",
            "nu" => "ν",
            "pi" => "π",
            "rho" => "ρ",
            "sigma" => "σ",
            "tau" => "τ",
            "phi" => "φ",
            "psi" => "ψ",
            "omega" => "ω",
            "us" => "µs",
            "um" => "µm",
            "deg" => "°",
            _ => return None,
        })
    }
    let mut out = String::with_capacity(s.len());
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        match symbol(word) {
            Some(sym) => out.push_str(sym),
            None => out.push_str(word),
        }
        word.clear();
    };
    for c in s.chars() {
        if c.is_ascii_alphabetic() {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// The most tick intervals an axis is given, whatever its range and step
/// (a bound on the tick loops).
pub const MAX_TICKS: i64 = 1000;

/// Tick values covering `[lo, hi]`: the multiples of a step of 1, 2 or 5
/// times a power of ten giving about `n` intervals.
pub fn linear_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * p);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    // About n ticks; a range whose ends lost the step in round-off (or
    // saturated the integer conversion) gets its ends only.
    if last.saturating_sub(first) > MAX_TICKS {
        return vec![lo, hi];
    }
    // k * step, rounded to the step's decimals so 3 * 0.2 reads 0.6.
    let decimals = (-step.log10().floor()).max(0.0) as i32 + 1;
    let unit = 10f64.powi(decimals);
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if decimals < 15 {
                (v * unit).round() / unit
            } else {
                v
            }
        })
        .collect()
}

/// Ticks of a log axis over `[lo, hi]` (both positive): the labelled
/// values (powers of ten, with 2 and 5 times them when the range spans
/// fewer than two decades, or the linear ticks when it spans less than one
/// power of ten) and the unlabelled ones (the other whole multiples of
/// each power of ten, for grid lines).
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return (vec![lo], Vec::new());
    }
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let decades = hi.log10() - lo.log10();
    let mults: &[f64] = if decades < 2.5 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let mut major = Vec::new();
    let mut minor = Vec::new();
    for e in e0..=e1 {
        let p = 10f64.powi(e);
        for m in 1..10 {
            // m * 10^e, exact for the decimal it names.
            let v = format!("{m}e{e}").parse::<f64>().unwrap_or(m as f64 * p);
            if !inside(v) {
                continue;
            }
            if mults.contains(&(m as f64)) {
                major.push(v);
            } else {
                minor.push(v);
            }
        }
    }
    if major.len() < 2 {
        return (linear_ticks(lo, hi, 4), minor);
    }
    (major, minor)
}

/// The text of every `<text>` element of an SVG document, trimmed (what a
/// reader of the figure sees written).
pub fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `v` with `decimals` decimals, or as `m×10ⁿ` with `digits` decimals in
/// the mantissa when `sci`.
fn format_tick(v: f64, sci: bool, decimals: usize) -> String {
    if v == 0.0 {
        return if sci {
            "0".into()
        } else {
            format!("{:.decimals$}", 0.0)
        };
    }
    if !sci {
        return format!("{v:.decimals$}");
    }
    let s = format!("{v:.decimals$e}");
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    let e: i32 = e.parse().unwrap_or(0);
    if m == "1" {
        format!("10{}", superscript(e))
    } else if m == "-1" {
        format!("−10{}", superscript(e))
    } else {
        format!("{m}×10{}", superscript(e))
    }
}

/// The labels of the ticks `ticks` (ascending) of one axis: plain decimals
/// while the largest magnitude is in `[1e-3, 1e5)`, `m×10ⁿ` otherwise;
/// every label with the same number of decimals, the fewest for which
/// neighbouring ticks read differently.
pub fn tick_labels(ticks: &[f64]) -> Vec<String> {
    let big = ticks.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let step = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let sci = !(1e-3..1e5).contains(&big);
    // Clean values: a tick within a millionth of a step of zero is zero.
    let clean: Vec<f64> = ticks
        .iter()
        .map(|&v| {
            if step.is_finite() && v.abs() < 1e-6 * step {
                0.0
            } else {
                v
            }
        })
        .collect();
    let start = if !step.is_finite() {
        0
    } else if sci {
        (big.log10().floor() - step.log10().floor()).max(0.0) as usize
    } else {
        (-step.log10().floor()).max(0.0) as usize
    };
    let distinct = |l: &[String]| l.windows(2).all(|w| w[0] != w[1]);
    let mut labels = Vec::new();
    for d in start..start + 12 {
        labels = clean.iter().map(|&v| format_tick(v, sci, d)).collect();
        if distinct(&labels) {
            break;
        }
    }
    labels
}

/// The labels of log-axis ticks: each value in its shortest decimal form
/// (`0.01`, `0.5`, `1`, `20`) while the largest magnitude is in
/// `[1e-3, 1e5)`, `m×10ⁿ` (`10ⁿ` for m = 1) otherwise.
pub fn log_tick_labels(ticks: &[f64]) -> Vec<String> {
    let big = ticks.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let sci = !(1e-3..1e5).contains(&big);
    ticks
        .iter()
        .map(|&v| {
            if !sci {
                return format!("{v}");
            }
            let s = format!("{v:e}");
            let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
            let e: i32 = e.parse().unwrap_or(0);
            match m {
                "1" => format!("10{}", superscript(e)),
                _ => format!("{m}×10{}", superscript(e)),
            }
        })
        .collect()
}

/// The range of the finite values of `vs` (positive ones only when
/// `positive`), or `None` without any.
pub fn finite_range(vs: impl Iterator<Item = f64>, positive: bool) -> Option<(f64, f64)> {
    let (lo, hi) = vs
        .filter(|v| v.is_finite() && (!positive || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// Whether the distinct finite positive values of `vs` are spaced more
/// evenly in their logarithm than in themselves: the spread (standard
/// deviation over mean) of the gaps between neighbouring values is
/// smaller for the logarithms.
pub fn geometric_spacing(vs: &[f64]) -> bool {
    let mut v: Vec<f64> = vs
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    if v.len() < 3 {
        return false;
    }
    let spread = |g: Vec<f64>| {
        let n = g.len() as f64;
        let mean = g.iter().sum::<f64>() / n;
        let var = g.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n;
        var.sqrt() / mean
    };
    let lin = spread(v.windows(2).map(|w| w[1] - w[0]).collect());
    let log = spread(v.windows(2).map(|w| (w[1] / w[0]).ln()).collect());
    log < lin
}
