//! Figures drawn with the `plotters` crate in one style ([`chart`]: the
//! embedded DejaVu Sans font, colours, ticks, Unicode labels), held as an
//! RGB [`Canvas`] and written as PNG with the `png` crate, with an SVG
//! document beside it for the figures that have one (the line plots).
//!
//! Figures: [`fig1`] (the seed paper's Fig. 1: disks greyscale by activity,
//! with a length scale bar and a labelled activity bar) and [`spacetime`]
//! (a field against time and height, with a labelled colour bar); the line
//! plots are [`crate::harness::plot`].

pub mod chart;
pub mod fig1;
pub mod spacetime;

use crate::error::CompareError;
use std::path::Path;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// White.
pub const WHITE: Rgb = [255, 255, 255];
/// Black.
pub const BLACK: Rgb = [0, 0, 0];

/// An RGB image, row-major from the top-left corner, and optionally the
/// same figure as an SVG document.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    data: Vec<u8>,
    svg: Option<String>,
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        let mut data = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            data.extend_from_slice(&background);
        }
        Self::from_rgb(width, height, data)
    }

    /// A canvas of the RGB pixels `data` (`3 width height` bytes).
    pub fn from_rgb(width: usize, height: usize, data: Vec<u8>) -> Self {
        assert_eq!(
            data.len(),
            3 * width * height,
            "RGB data of the canvas size"
        );
        Self {
            width,
            height,
            data,
            svg: None,
        }
    }

    /// The same canvas with the SVG document `svg` of the same figure.
    pub fn with_svg(mut self, svg: String) -> Self {
        self.svg = Some(svg);
        self
    }

    /// The SVG document of the figure, if it has one.
    pub fn svg(&self) -> Option<&str> {
        self.svg.as_deref()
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

    /// Writes the canvas as a PNG file, and its SVG document (if any)
    /// beside it with the extension `svg`, atomically
    /// ([`crate::output::write_atomic`]).
    pub fn write_png(&self, path: &Path) -> Result<(), CompareError> {
        let bytes = self.to_png()?;
        crate::output::write_atomic(path, &bytes)?;
        if let Some(svg) = &self.svg {
            crate::output::write_atomic(&path.with_extension("svg"), svg.as_bytes())?;
        }
        Ok(())
    }
}

/// A figure-drawing failure as the crate's error.
pub(crate) fn draw_error(e: String) -> CompareError {
    CompareError::Png(format!("drawing: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grey_canvas_encodes_as_greyscale() {
        let mut data = vec![200u8; 6 * 4 * 3];
        data[3 * 7..3 * 8].copy_from_slice(&[90, 90, 90]);
        let c = Canvas::from_rgb(6, 4, data);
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
    fn png_round_trip_and_svg_beside() {
        let mut data = [10u8, 20, 30].repeat(7 * 5);
        data[3 * 8..3 * 9].copy_from_slice(&[200, 100, 50]);
        let c = Canvas::from_rgb(7, 5, data).with_svg("<svg/>".into());
        let bytes = c.to_png().unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (7, 5));
        assert_eq!(&buf[..info.buffer_size()], &c.data[..]);
        let dir = tempfile::tempdir().unwrap();
        c.write_png(&dir.path().join("a.png")).unwrap();
        let svg = std::fs::read_to_string(dir.path().join("a.svg")).unwrap();
        assert_eq!(svg, "<svg/>");
    }
}
