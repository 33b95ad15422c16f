//! Draws the scaling figure of docs/performance.md: collisions per second
//! and resident bytes per particle against N (log scale), from a CSV of
//! measured figures, as PNG and as SVG beside it.
//!
//! ```text
//! cargo run -p ed --release --example scaling_plot -- docs/figures/ed_scaling.csv docs/figures/ed_scaling.png
//! ```
//!
//! The CSV has a header line and rows `n,mcoll_per_s,bytes_per_particle`
//! (the medians of `cargo bench --bench ed_events` and the output of the
//! `memory` test; an empty field is a figure not measured). Two panels side
//! by side, points joined by lines, drawn with `plotters` in the style of
//! every other figure: the same source file as the comparison figures
//! (`compare/src/render/chart.rs`, included here), so the same font,
//! colours, ticks and labels.

use std::error::Error;
use std::fs::File;
use std::io::BufWriter;

#[path = "../../compare/src/render/chart.rs"]
#[allow(dead_code)]
mod chart;

use chart::{Line, LineChart, Marker, Scale};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

const W: u32 = 960;
const H: u32 = 420;

fn panel(
    title: &str,
    y_label: &str,
    pts: &[(f64, f64)],
    colour: plotters::style::RGBColor,
) -> LineChart {
    LineChart {
        title: title.into(),
        x_label: "N (disks)".into(),
        y_label: y_label.into(),
        x_scale: Scale::Log,
        y_scale: Scale::Linear,
        y_zero: true,
        legend: false,
        lines: vec![Line {
            name: "ED".into(),
            colour,
            marker: Marker::Square,
            width: 2.0,
            points: pts.to_vec(),
            layer: 0,
        }],
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    charts: &[LineChart; 2],
    s: f64,
) -> Result<(), String> {
    let (w, _) = root.dim_in_pixel();
    let (left, right) = root.split_horizontally(w as i32 / 2);
    chart::draw_line_chart(&left, &charts[0], s)?;
    chart::draw_line_chart(&right, &charts[1], s)
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (input, output) = match args.as_slice() {
        [_, i, o] => (i.as_str(), o.as_str()),
        _ => return Err("usage: scaling_plot <figures.csv> <out.png>".into()),
    };
    let text = std::fs::read_to_string(input)?;
    let (mut rate, mut mem) = (Vec::new(), Vec::new());
    for (k, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let [n, r, b] = f.as_slice() else {
            return Err(format!("line {}: expected 3 fields, found {}", k + 1, f.len()).into());
        };
        let n: f64 = n.parse().map_err(|e| format!("line {}: N: {e}", k + 1))?;
        if !r.is_empty() {
            rate.push((
                n,
                r.parse::<f64>()
                    .map_err(|e| format!("line {}: rate: {e}", k + 1))?,
            ));
        }
        if !b.is_empty() {
            mem.push((
                n,
                b.parse::<f64>()
                    .map_err(|e| format!("line {}: bytes: {e}", k + 1))?,
            ));
        }
    }
    let charts = [
        panel(
            "collisions per second (gas, φ = 0.5)",
            "million collisions / s",
            &rate,
            chart::RED,
        ),
        panel("resident memory", "bytes per particle", &mem, chart::BLUE),
    ];
    let rgb = chart::rgb_image(W, H, |a, s| draw(a, &charts, s))?;
    let svg = chart::svg_image(W, H, |a, s| draw(a, &charts, s))?;
    let mut enc = png::Encoder::new(BufWriter::new(File::create(output)?), W, H);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    enc.write_header()?.write_image_data(&rgb)?;
    let svg_path = std::path::Path::new(output).with_extension("svg");
    std::fs::write(&svg_path, svg)?;
    eprintln!("wrote {output} and {}", svg_path.display());
    Ok(())
}
