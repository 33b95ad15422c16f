use super::*;

#[test]
fn narrow_ranges_get_distinct_labels() {
    // The wall-friction eps plot: every value near 0.99.
    let t = linear_ticks(0.985, 0.995, 5);
    assert_eq!(t, vec![0.986, 0.988, 0.99, 0.992, 0.994]);
    assert_eq!(
        tick_labels(&t),
        ["0.986", "0.988", "0.990", "0.992", "0.994"]
    );
    // Narrower still: a band of a few millionths around 0.99.
    let t = linear_ticks(0.989_996, 0.990_004, 5);
    let l = tick_labels(&t);
    assert!(t.len() >= 4, "{t:?}");
    assert!(l.windows(2).all(|w| w[0] != w[1]), "{l:?}");
    assert_eq!(l[0], "0.989996");
    // Large and small magnitudes go scientific, still distinct.
    let l = tick_labels(&linear_ticks(1.0e-5, 1.2e-5, 4));
    assert_eq!(
        l,
        [
            "1.00×10⁻⁵",
            "1.05×10⁻⁵",
            "1.10×10⁻⁵",
            "1.15×10⁻⁵",
            "1.20×10⁻⁵"
        ]
    );
    assert_eq!(tick_labels(&[0.0, 20.0, 40.0]), ["0", "20", "40"]);
    assert_eq!(tick_labels(&[-0.5, 0.0, 0.5]), ["-0.5", "0.0", "0.5"]);
}

#[test]
fn linear_ticks_are_round() {
    assert_eq!(
        linear_ticks(0.0, 1.0, 5),
        vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    );
    let t = linear_ticks(0.0, 90.0, 6);
    assert_eq!(t, vec![0.0, 20.0, 40.0, 60.0, 80.0]);
}

#[test]
fn extreme_ranges_get_few_ticks() {
    // Ranges at the ends of f64 (user-scaled values such as a 1e300 mm
    // slice): the tick loop ends with at most MAX_TICKS + 1 ticks, each
    // labelled.
    let big = f64::MAX;
    for (lo, hi) in [
        (-1e300, 1e300),
        (0.0, big),
        (-big, big),
        (1e300, 1e300 * (1.0 + 1e-15)),
        (-1e-300, 1e-300),
        (0.0, 5e-324),
    ] {
        let t = linear_ticks(lo, hi, 5);
        assert!(
            !t.is_empty() && t.len() as i64 <= MAX_TICKS + 1,
            "{lo} {hi}: {}",
            t.len()
        );
        assert_eq!(tick_labels(&t).len(), t.len());
    }
}

#[test]
fn log_ticks_are_decades() {
    // Chung-Ooi speeds 0.01 to 1 m/s: the decades, labelled plainly,
    // with 2 and 5 times them (fewer than three decades).
    let (major, minor) = log_ticks(0.01, 1.0);
    assert_eq!(major, vec![0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]);
    assert_eq!(
        log_tick_labels(&major),
        ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"]
    );
    assert!(minor.contains(&0.03) && minor.contains(&0.9));
    // Many decades: powers of ten only, in ×10ⁿ form beyond 1e5.
    let (major, _) = log_ticks(1e3, 1e6);
    assert_eq!(major, vec![1e3, 1e4, 1e5, 1e6]);
    assert_eq!(log_tick_labels(&major), ["10³", "10⁴", "10⁵", "10⁶"]);
    assert_eq!(log_tick_labels(&[1e3, 1e4]), ["1000", "10000"]);
    // Auto scale: speeds spanning two decades go log, angles from 0 do not.
    let a = Axis::fit(&[0.01, 0.1, 1.0], Scale::Auto, 0.0, 6).unwrap();
    // Heights 0.5 to 70 mm in even slices span two decades too, but
    // are spaced evenly: linear.
    let heights: Vec<f64> = (0..70).map(|k| 0.5 + k as f64).collect();
    assert!(!Axis::fit(&heights, Scale::Auto, 0.0, 6).unwrap().log);
    assert!(a.log);
    assert_eq!(a.map(0.1), Some(-1.0));
    assert!(
        !Axis::fit(&[0.0, 45.0, 85.0], Scale::Auto, 0.0, 6)
            .unwrap()
            .log
    );
}

#[test]
fn labels_use_symbols() {
    assert_eq!(pretty("psi [deg]"), "ψ [°]");
    assert_eq!(pretty("eps_eff"), "ε_eff");
    assert_eq!(pretty("duration [us]"), "duration [µs]");
    assert_eq!(pretty("status beta0 sigma_yy"), "status β0 σ_yy");
}

fn chart(lines: Vec<Line>) -> LineChart {
    LineChart {
        title: "t".into(),
        x_label: "psi [deg]".into(),
        y_label: "beta".into(),
        x_scale: Scale::Auto,
        y_scale: Scale::Linear,
        y_zero: false,
        legend: true,
        lines,
    }
}

#[test]
fn legend_lists_curves_with_data_only() {
    let ed = Line {
        name: "ED".into(),
        colour: INK,
        marker: Marker::Disk,
        width: 1.5,
        points: vec![(0.0, 0.5), (10.0, 0.4)],
        layer: 0,
    };
    let empty = Line {
        name: "analytic".into(),
        colour: GREEN,
        marker: Marker::None,
        width: 2.0,
        points: vec![(0.0, f64::NAN), (10.0, f64::NAN)],
        layer: 1,
    };
    let svg = svg_image(600, 400, |a, s| {
        draw_line_chart(a, &chart(vec![ed.clone(), empty]), s)
    })
    .unwrap();
    let texts = svg_texts(&svg);
    assert!(texts.iter().any(|t| t == "ED"), "{texts:?}");
    assert!(!svg.contains("analytic"), "{svg}");
    // Unicode axis labels reach the SVG as text.
    assert!(texts.iter().any(|t| t == "ψ [°]"), "{texts:?}");
    assert!(texts.iter().any(|t| t == "β"), "{texts:?}");
    assert!(svg.contains(FONT));
    // The PNG path renders too, to the requested size.
    let rgb = rgb_image(300, 200, |a, s| draw_line_chart(a, &chart(vec![ed]), s)).unwrap();
    assert_eq!(rgb.len(), 300 * 200 * 3);
    assert!(rgb.iter().any(|&v| v < 50));
}

#[test]
fn downsample_averages_blocks() {
    // 2 x 1 output from 4 x 2: left block all 0, right block half 255.
    let mut big = vec![0u8; 4 * 2 * 3];
    for i in [2usize, 3] {
        big[3 * i..3 * i + 3].copy_from_slice(&[255; 3]);
    }
    let out = downsample(&big, 2, 1, 2);
    assert_eq!(out, vec![0, 0, 0, 128, 128, 128]);
}
