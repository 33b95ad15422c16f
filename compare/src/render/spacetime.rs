//! A space-time picture: a field sampled at a series of times over
//! horizontal slices, drawn with time to the right and height upwards, the
//! value in grey (white at `v_min`, black at `v_max`, linear; NaN in a pale
//! colour). Each sample fills the time interval up to the next one, each
//! slice its height interval. Ticks on both axes, labelled in ms and mm.

use super::{Canvas, Rgb, BLACK, WHITE};

/// The data of a space-time picture.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceTime {
    /// Sampling times, s, increasing.
    pub times: Vec<f64>,
    /// Bottom of the lowest slice, m.
    pub y0: f64,
    /// Slice height, m.
    pub dy: f64,
    /// `values[k][j]`: the field at time `k` in slice `j`.
    pub values: Vec<Vec<f64>>,
}

/// Look of the picture.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceTimeStyle {
    /// Value drawn white.
    pub v_min: f64,
    /// Value drawn black.
    pub v_max: f64,
    /// Width of the plot area, pixels.
    pub plot_w: usize,
    /// Pixels per slice.
    pub px_per_slice: usize,
    /// Title above the plot.
    pub title: String,
    /// Time between labelled ticks, s.
    pub t_tick: f64,
    /// Height between labelled ticks, m.
    pub y_tick: f64,
}

const LEFT: i64 = 110;
const TOP: i64 = 30;
const BOTTOM: i64 = 50;
const RIGHT: i64 = 90;
const NAN_COLOUR: Rgb = [235, 225, 200];

/// Draws the picture.
pub fn render_spacetime(st: &SpaceTime, style: &SpaceTimeStyle) -> Canvas {
    let n_slices = st.values.first().map_or(0, |v| v.len());
    let pw = style.plot_w as i64;
    let ph = (n_slices * style.px_per_slice) as i64;
    let mut c = Canvas::new(
        (LEFT + pw + RIGHT) as usize,
        (TOP + ph + BOTTOM) as usize,
        WHITE,
    );
    c.text(LEFT, 8, &style.title, 2, BLACK);
    let (t0, t1) = match (st.times.first(), st.times.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        _ => return c,
    };
    // Sample k covers [times[k], times[k + 1]); the last one a mean interval.
    let mean_dt = (t1 - t0) / (st.times.len() - 1) as f64;
    let t_end = t1 + mean_dt;
    let grey = |v: f64| -> Rgb {
        if !v.is_finite() {
            return NAN_COLOUR;
        }
        let t = ((v - style.v_min) / (style.v_max - style.v_min)).clamp(0.0, 1.0);
        let g = (255.0 * (1.0 - t)).round() as u8;
        [g, g, g]
    };
    for u in 0..pw {
        let t = t0 + (u as f64 + 0.5) / pw as f64 * (t_end - t0);
        let k = st.times.partition_point(|&s| s <= t).saturating_sub(1);
        for j in 0..n_slices {
            let y = TOP + ph - ((j + 1) * style.px_per_slice) as i64;
            c.fill_rect(
                LEFT + u,
                y,
                1,
                style.px_per_slice as i64,
                grey(st.values[k][j]),
            );
        }
    }
    // Frame and ticks.
    c.line(LEFT - 1, TOP, LEFT - 1, TOP + ph, 1, BLACK);
    c.line(LEFT + pw, TOP, LEFT + pw, TOP + ph, 1, BLACK);
    c.line(LEFT - 1, TOP - 1, LEFT + pw, TOP - 1, 1, BLACK);
    c.line(LEFT - 1, TOP + ph, LEFT + pw, TOP + ph, 1, BLACK);
    if style.t_tick > 0.0 {
        let mut t = (t0 / style.t_tick).ceil() * style.t_tick;
        while t <= t_end + 1e-12 {
            let u = LEFT + ((t - t0) / (t_end - t0) * pw as f64).round() as i64;
            c.line(u, TOP + ph, u, TOP + ph + 5, 1, BLACK);
            c.text_centred(u, TOP + ph + 9, &format!("{}", (t * 1e3).round()), 1, BLACK);
            t += style.t_tick;
        }
    }
    c.text_centred(LEFT + pw / 2, TOP + ph + 26, "time (ms)", 1, BLACK);
    if style.y_tick > 0.0 && n_slices > 0 {
        let y_top = st.y0 + n_slices as f64 * st.dy;
        let mut y = (st.y0 / style.y_tick).ceil() * style.y_tick;
        while y <= y_top + 1e-12 {
            let v = TOP + ph - ((y - st.y0) / (y_top - st.y0) * ph as f64).round() as i64;
            c.line(LEFT - 6, v, LEFT - 1, v, 1, BLACK);
            let label = format!("{}", (y * 1e3).round());
            c.text(
                LEFT - 8 - Canvas::text_width(&label, 1) as i64,
                v - 4,
                &label,
                1,
                BLACK,
            );
            y += style.y_tick;
        }
    }
    c.text(4, TOP + ph / 2 - 4, "y (mm)", 1, BLACK);
    // Colour bar.
    let bx = LEFT + pw + 20;
    let bh = ph.min(200);
    for v in 0..bh {
        let t = 1.0 - v as f64 / (bh - 1).max(1) as f64;
        c.fill_rect(
            bx,
            TOP + v,
            16,
            1,
            grey(style.v_min + t * (style.v_max - style.v_min)),
        );
    }
    c.line(bx - 1, TOP - 1, bx - 1, TOP + bh, 1, BLACK);
    c.line(bx + 16, TOP - 1, bx + 16, TOP + bh, 1, BLACK);
    c.line(bx - 1, TOP - 1, bx + 16, TOP - 1, 1, BLACK);
    c.line(bx - 1, TOP + bh, bx + 16, TOP + bh, 1, BLACK);
    c.text(bx + 20, TOP, &format!("{}", style.v_max), 1, BLACK);
    c.text(bx + 20, TOP + bh - 8, &format!("{}", style.v_min), 1, BLACK);
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_land_where_their_time_and_height_are() {
        // Two samples at 0 and 1 ms, two slices; value 1 only in the upper
        // slice of the second sample.
        let st = SpaceTime {
            times: vec![0.0, 1e-3],
            y0: 0.0,
            dy: 1e-3,
            values: vec![vec![0.0, 0.0], vec![0.0, 1.0]],
        };
        let style = SpaceTimeStyle {
            v_min: 0.0,
            v_max: 1.0,
            plot_w: 100,
            px_per_slice: 10,
            title: "phi".into(),
            t_tick: 1e-3,
            y_tick: 1e-3,
        };
        let c = render_spacetime(&st, &style);
        // The plot spans 2 ms over 100 px: the second sample is u >= 50; the
        // upper slice is rows TOP..TOP+10.
        assert_eq!(c.get((LEFT + 75) as usize, (TOP + 5) as usize), Some(BLACK));
        assert_eq!(c.get((LEFT + 25) as usize, (TOP + 5) as usize), Some(WHITE));
        assert_eq!(
            c.get((LEFT + 75) as usize, (TOP + 15) as usize),
            Some(WHITE)
        );
    }
}
