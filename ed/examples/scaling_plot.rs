//! Draws the scaling figure of docs/performance.md: collisions per second
//! and resident bytes per particle against N (log scale), from a CSV of
//! measured figures.
//!
//! ```text
//! cargo run -p ed --release --example scaling_plot -- docs/figures/ed_scaling.csv docs/figures/ed_scaling.png
//! ```
//!
//! The CSV has a header line and rows `n,mcoll_per_s,bytes_per_particle`
//! (the medians of `cargo bench --bench ed_events` and the output of the
//! `memory` test; an empty field is a figure not measured). Two panels side
//! by side, points joined by lines, axes with labelled ticks (8x8 bitmap
//! font). No plotting library: a few rasteriser lines and the `png` crate.

use std::error::Error;
use std::fs::File;
use std::io::BufWriter;

const W: usize = 960;
const H: usize = 420;
const PANEL_W: usize = W / 2;

struct Canvas {
    px: Vec<[u8; 3]>,
}

impl Canvas {
    fn new() -> Self {
        Self {
            px: vec![[255; 3]; W * H],
        }
    }

    fn dot(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if (0..W as i64).contains(&x) && (0..H as i64).contains(&y) {
            self.px[y as usize * W + x as usize] = c;
        }
    }

    /// A line by uniform sampling (thick: 2 px).
    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
        let steps = ((x1 - x0).abs().max((y1 - y0).abs()) as usize).max(1);
        for k in 0..=steps {
            let f = k as f64 / steps as f64;
            let (x, y) = (x0 + f * (x1 - x0), y0 + f * (y1 - y0));
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                self.dot(x as i64 + dx, y as i64 + dy, c);
            }
        }
    }

    fn square(&mut self, (x, y): (f64, f64), c: [u8; 3]) {
        for dy in -3..=3 {
            for dx in -3..=3 {
                self.dot(x as i64 + dx, y as i64 + dy, c);
            }
        }
    }

    fn text(&mut self, x: i64, y: i64, s: &str) {
        for (k, ch) in s.chars().enumerate() {
            let glyph = font8x8::legacy::BASIC_LEGACY
                .get(ch as usize)
                .copied()
                .unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        self.dot(x + 8 * k as i64 + col, y + row as i64, [0; 3]);
                    }
                }
            }
        }
    }

    fn save(&self, path: &str) -> Result<(), Box<dyn Error>> {
        let mut enc = png::Encoder::new(BufWriter::new(File::create(path)?), W as u32, H as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header()?;
        w.write_image_data(&self.px.concat())?;
        Ok(())
    }
}

/// One panel: `ys[k]` against `log10 n[k]`, the y axis from 0 to `y_max`.
fn panel(
    c: &mut Canvas,
    left: usize,
    title: &str,
    pts: &[(f64, f64)],
    y_max: f64,
    colour: [u8; 3],
) {
    let (x0, x1) = (left as f64 + 70.0, (left + PANEL_W) as f64 - 20.0);
    let (y0, y1) = (H as f64 - 50.0, 40.0);
    let (lmin, lmax) = (3.0, 6.0);
    let xs = |n: f64| x0 + (n.log10() - lmin) / (lmax - lmin) * (x1 - x0);
    let ys = |v: f64| y0 - v / y_max * (y0 - y1);
    let axis = [0, 0, 0];
    c.line((x0, y0), (x1, y0), axis);
    c.line((x0, y0), (x0, y1), axis);
    for e in 3..=6 {
        let x = xs(10f64.powi(e));
        c.line((x, y0), (x, y0 + 5.0), axis);
        c.text(x as i64 - 16, y0 as i64 + 10, &format!("1e{e}"));
    }
    for k in 0..=4 {
        let v = y_max * k as f64 / 4.0;
        let y = ys(v);
        c.line((x0 - 5.0, y), (x0, y), axis);
        let label = if y_max < 10.0 {
            format!("{v:.2}")
        } else {
            format!("{v:.0}")
        };
        c.text(left as i64 + 10, y as i64 - 4, &label);
    }
    c.text(left as i64 + 70, 15, title);
    c.text(((x0 + x1) / 2.0) as i64 - 4, H as i64 - 20, "N");
    let scr: Vec<(f64, f64)> = pts.iter().map(|&(n, v)| (xs(n), ys(v))).collect();
    for w in scr.windows(2) {
        c.line(w[0], w[1], colour);
    }
    for &p in &scr {
        c.square(p, colour);
    }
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
    let top = |v: &[(f64, f64)], step: f64| {
        (v.iter().map(|p| p.1).fold(0.0, f64::max) / step)
            .ceil()
            .max(1.0)
            * step
    };
    let mut c = Canvas::new();
    panel(
        &mut c,
        0,
        "M collisions/s (gas, phi 0.5)",
        &rate,
        top(&rate, 1.0),
        [200, 40, 40],
    );
    panel(
        &mut c,
        PANEL_W,
        "resident bytes/particle",
        &mem,
        top(&mem, 100.0),
        [40, 80, 200],
    );
    c.save(output)?;
    eprintln!("wrote {output}");
    Ok(())
}
