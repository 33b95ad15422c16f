//! PNG figures drawn without system fonts: an RGB [`Canvas`] with filled,
//! anti-aliased disks, rectangles and lines, text in the 8x8 bitmap font of
//! the `font8x8` crate (scaled by whole pixels), written with the `png`
//! crate.
//!
//! Anti-aliasing of a disk of radius `r` (pixels) centred at `c`: a pixel
//! centre at distance `d` from `c` is covered by the fraction
//! `clamp(r - d + 1/2, 0, 1)`, the exact coverage of a straight edge crossing
//! the pixel perpendicular to its radius; the outline is a ring of width
//! `w` drawn the same way.
//!
//! Figures: [`fig1`] (the seed paper's Fig. 1: disks greyscale by activity)
//! and [`spacetime`] (a field against time and height).

pub mod fig1;
pub mod spacetime;

use crate::error::CompareError;
use font8x8::UnicodeFonts;
use std::path::Path;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// White.
pub const WHITE: Rgb = [255, 255, 255];
/// Black.
pub const BLACK: Rgb = [0, 0, 0];

/// An RGB image, row-major from the top-left corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    data: Vec<u8>,
}

fn mix(a: u8, b: u8, t: f64) -> u8 {
    (a as f64 + (b as f64 - a as f64) * t)
        .round()
        .clamp(0.0, 255.0) as u8
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        let mut data = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            data.extend_from_slice(&background);
        }
        Self {
            width,
            height,
            data,
        }
    }

    /// Width, pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The colour at `(x, y)`; `None` outside.
    pub fn get(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| {
            let k = 3 * (y * self.width + x);
            [self.data[k], self.data[k + 1], self.data[k + 2]]
        })
    }

    /// Blends `c` over the pixel at `(x, y)` with opacity `alpha` in [0, 1];
    /// pixels outside are ignored.
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, alpha: f64) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height || alpha <= 0.0 {
            return;
        }
        let k = 3 * (y as usize * self.width + x as usize);
        let t = alpha.min(1.0);
        for (d, &src) in self.data[k..k + 3].iter_mut().zip(&c) {
            *d = mix(*d, src, t);
        }
    }

    /// Fills the rectangle `[x0, x0 + w) x [y0, y0 + h)` (clipped).
    pub fn fill_rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, c: Rgb) {
        for y in y0.max(0)..(y0 + h).min(self.height as i64) {
            for x in x0.max(0)..(x0 + w).min(self.width as i64) {
                let k = 3 * (y as usize * self.width + x as usize);
                self.data[k..k + 3].copy_from_slice(&c);
            }
        }
    }

    /// A filled, anti-aliased disk of radius `r` at `(cx, cy)` (pixels, may
    /// be fractional) with an outline ring of width `outline_w` pixels in
    /// `outline` (none if `outline_w <= 0`).
    pub fn disk(&mut self, cx: f64, cy: f64, r: f64, fill: Rgb, outline: Rgb, outline_w: f64) {
        self.disk_in_columns((cx, cy, r), fill, outline, outline_w, (i64::MIN, i64::MAX));
    }

    /// [`Canvas::disk`] drawn only in the columns `x_min <= x < x_max`
    /// (`columns`, pixels).
    pub fn disk_in_columns(
        &mut self,
        (cx, cy, r): (f64, f64, f64),
        fill: Rgb,
        outline: Rgb,
        outline_w: f64,
        (x_min, x_max): (i64, i64),
    ) {
        let x0 = ((cx - r - 1.0).floor() as i64).max(x_min);
        let x1 = ((cx + r + 1.0).ceil() as i64).min(x_max - 1);
        let y0 = (cy - r - 1.0).floor() as i64;
        let y1 = (cy + r + 1.0).ceil() as i64;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let d = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
                let cover = (r - d + 0.5).clamp(0.0, 1.0);
                if cover <= 0.0 {
                    continue;
                }
                self.blend(x, y, fill, cover);
                if outline_w > 0.0 {
                    // Inside the ring [r - w, r]: coverage of the ring.
                    let inner = (r - outline_w - d + 0.5).clamp(0.0, 1.0);
                    self.blend(x, y, outline, cover - inner);
                }
            }
        }
    }

    /// A horizontal or vertical line of thickness `t` pixels from `(x0, y0)`
    /// to `(x1, y1)` (any other direction draws its bounding rectangle).
    pub fn line(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, t: i64, c: Rgb) {
        let (xa, xb) = (x0.min(x1), x0.max(x1));
        let (ya, yb) = (y0.min(y1), y0.max(y1));
        if xa == xb {
            self.fill_rect(xa - t / 2, ya, t, yb - ya + 1, c);
        } else if ya == yb {
            self.fill_rect(xa, ya - t / 2, xb - xa + 1, t, c);
        } else {
            self.fill_rect(xa, ya, xb - xa + 1, yb - ya + 1, c);
        }
    }

    /// Width in pixels of `text` at `scale` (8 pixels per character per scale).
    pub fn text_width(text: &str, scale: usize) -> usize {
        text.chars().count() * 8 * scale
    }

    /// Draws `text` with its top-left corner at `(x, y)`, each font pixel a
    /// `scale` x `scale` square. Characters without a glyph in the basic
    /// Latin set draw as blanks.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let s = scale as i64;
        for (k, ch) in text.chars().enumerate() {
            let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
                continue;
            };
            let gx = x + k as i64 * 8 * s;
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        self.fill_rect(gx + col * s, y + row as i64 * s, s, s, c);
                    }
                }
            }
        }
    }

    /// Draws `text` centred horizontally on `cx`.
    pub fn text_centred(&mut self, cx: i64, y: i64, text: &str, scale: usize, c: Rgb) {
        let w = Self::text_width(text, scale) as i64;
        self.text(cx - w / 2, y, text, scale, c);
    }

    /// Whether every pixel is a grey (`r = g = b`).
    pub fn is_grey(&self) -> bool {
        self.data
            .chunks_exact(3)
            .all(|p| p[0] == p[1] && p[1] == p[2])
    }

    /// Encodes the canvas as an 8-bit PNG: greyscale when every pixel is a
    /// grey (a third of the size), RGB otherwise.
    pub fn to_png(&self) -> Result<Vec<u8>, CompareError> {
        let grey = self.is_grey();
        let data: Vec<u8> = if grey {
            self.data.chunks_exact(3).map(|p| p[0]).collect()
        } else {
            self.data.clone()
        };
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            enc.set_color(if grey {
                png::ColorType::Grayscale
            } else {
                png::ColorType::Rgb
            });
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::High);
            let mut w = enc
                .write_header()
                .map_err(|e| CompareError::Png(e.to_string()))?;
            w.write_image_data(&data)
                .map_err(|e| CompareError::Png(e.to_string()))?;
        }
        Ok(out)
    }

    /// Writes the canvas as a PNG file, atomically
    /// ([`crate::output::write_atomic`]).
    pub fn write_png(&self, path: &Path) -> Result<(), CompareError> {
        let bytes = self.to_png()?;
        crate::output::write_atomic(path, &bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disk_covers_its_area() {
        // The anti-aliased coverage of a disk of radius 10 px sums to its
        // area within a few pixels (the edge rule is exact for straight
        // edges; curvature errs by O(1/r) per edge pixel).
        let mut c = Canvas::new(40, 40, WHITE);
        c.disk(20.0, 20.0, 10.0, BLACK, BLACK, 0.0);
        let dark: f64 = (0..40)
            .flat_map(|y| (0..40).map(move |x| (x, y)))
            .map(|(x, y)| 1.0 - c.get(x, y).unwrap()[0] as f64 / 255.0)
            .sum();
        let area = std::f64::consts::PI * 100.0;
        assert!((dark - area).abs() < 3.0, "dark {dark}, area {area}");
        assert_eq!(c.get(20, 20), Some(BLACK));
        assert_eq!(c.get(0, 0), Some(WHITE));
    }

    #[test]
    fn text_draws_glyph_pixels() {
        let mut c = Canvas::new(16, 8, WHITE);
        c.text(0, 0, "I", 1, BLACK);
        let dark = (0..8)
            .flat_map(|y| (0..8).map(move |x| (x, y)))
            .filter(|&(x, y)| c.get(x, y) == Some(BLACK))
            .count();
        // The 8x8 'I' has a few dozen set pixels; the second cell is blank.
        assert!(dark > 10, "{dark}");
        assert!((8..16).all(|x| (0..8).all(|y| c.get(x, y) == Some(WHITE))));
        assert_eq!(Canvas::text_width("abc", 2), 48);
    }

    #[test]
    fn grey_canvas_encodes_as_greyscale() {
        let mut c = Canvas::new(6, 4, [200, 200, 200]);
        c.disk(3.0, 2.0, 1.5, BLACK, [90, 90, 90], 0.5);
        assert!(c.is_grey());
        let bytes = c.to_png().unwrap();
        let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        assert_eq!(r.info().color_type, png::ColorType::Grayscale);
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        let expect: Vec<u8> = c.data.chunks_exact(3).map(|p| p[0]).collect();
        assert_eq!(&buf[..info.buffer_size()], &expect[..]);
    }

    #[test]
    fn png_round_trip() {
        let mut c = Canvas::new(7, 5, [10, 20, 30]);
        c.fill_rect(1, 1, 2, 2, [200, 100, 50]);
        let bytes = c.to_png().unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (7, 5));
        assert_eq!(&buf[..info.buffer_size()], &c.data[..]);
    }
}
