//! Cracks: empty regions that cut the pipe from one side wall to the other.
//!
//! Definition (stated again in `docs/pipe-fall.md`). Cut the pipe width `L`
//! into `K = round(L / c)` columns of equal width (default `c = d0 / 2`).
//! In each column, every disk that reaches into the column strip covers the
//! height interval `y_c +- sqrt(a^2 - dx^2)`, where `dx` is the horizontal
//! distance from the disk centre to the strip (0 if the centre is inside):
//! that is exactly the disk's vertical extent within the strip. A *column
//! gap* is an interval between two covered intervals of the same column
//! (so with material above and below it) of height at least `h_min`
//! (default `0.05 d0`): the rectangle it spans in the column holds no disk
//! material. Gaps of neighbouring columns are *connected* when their height
//! intervals overlap by at least `h_min`, so a passage at least `h_min` tall
//! joins them. A *crack* is a connected set of gaps that reaches both walls
//! (the first and the last column), with at least `n_min` disks (default two
//! layers, `2 round(L / d0)`) above and below its mean height, so the
//! dilute top and bottom layers of the falling pile do not count. It is
//! therefore a free path across the whole pipe, of clearance at least
//! `h_min` everywhere, not necessarily straight or horizontal.
//!
//! A crack's *position* is the mean mid-height of its gaps; its *width* is
//! the mean over columns of the gap height it has in that column (summed if
//! it branches), and its *narrowest* width the minimum of those.
//!
//! Tracking: a crack seen at time `t` continues a crack seen at the previous
//! sample `t'` if its position is within `tol` (default `d0 / 2`) of the
//! earlier position advanced with the local velocity, `y' + v (t - t')`
//! (`v`: mass-weighted mean `v_y` of the disks whose centre lies within
//! `2 a_max` of the crack's position); pairs are matched nearest first. A
//! crack that is not continued at one sample ends there. Its *lifetime* is
//! the time between its first and its last sighting (0 if seen once).

use super::Pipe;
use scene::Snapshot;

/// Parameters of the crack detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrackParams {
    /// Column width `c`, m (default `d0 / 2`).
    pub column_width: f64,
    /// Minimum clearance `h_min`, m (default `0.05 d0`).
    pub min_gap: f64,
    /// Minimum number of disks above and below a crack, `n_min`.
    pub min_disks_each_side: usize,
}

impl CrackParams {
    /// The defaults for mean diameter `d0` in a pipe of width `width`, m.
    pub fn for_diameter(d0: f64, width: f64) -> Self {
        Self {
            column_width: 0.5 * d0,
            min_gap: 0.05 * d0,
            min_disks_each_side: 2 * (width / d0).round().max(1.0) as usize,
        }
    }
}

/// One crack found in one snapshot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crack {
    /// Mean mid-height of its gaps, m.
    pub y: f64,
    /// Lowest bottom of its gaps, m.
    pub y_lo: f64,
    /// Highest top of its gaps, m.
    pub y_hi: f64,
    /// Mean over columns of its height, m.
    pub width: f64,
    /// Smallest over columns of its height, m.
    pub min_width: f64,
    /// Disks with their centre above `y`.
    pub disks_above: usize,
    /// Disks with their centre below `y`.
    pub disks_below: usize,
    /// Mass-weighted mean `v_y` of the disks whose centre is within `2 a_max`
    /// of `y`, m/s (0 if there are none).
    pub v_y: f64,
}

#[derive(Debug, Clone, Copy)]
struct Gap {
    col: usize,
    lo: f64,
    hi: f64,
}

fn find(parent: &mut [usize], mut k: usize) -> usize {
    while parent[k] != k {
        parent[k] = parent[parent[k]];
        k = parent[k];
    }
    k
}

/// Finds the cracks of a snapshot (see the module docs), lowest first.
pub fn find_cracks(snap: &Snapshot, pipe: &Pipe, p: &CrackParams) -> Vec<Crack> {
    let k_cols = ((pipe.width() / p.column_width).round() as usize).max(1);
    let cw = pipe.width() / k_cols as f64;
    let mut cover: Vec<Vec<(f64, f64)>> = vec![Vec::new(); k_cols];
    for (pos, &a) in snap.pos.iter().zip(&snap.radius) {
        let first = (((pos.x - a - pipe.x_left) / cw).floor().max(0.0) as usize).min(k_cols - 1);
        let last = (((pos.x + a - pipe.x_left) / cw).floor().max(0.0) as usize).min(k_cols - 1);
        for (col, c) in cover.iter_mut().enumerate().take(last + 1).skip(first) {
            let x0 = pipe.x_left + col as f64 * cw;
            let dx = if pos.x < x0 {
                x0 - pos.x
            } else if pos.x > x0 + cw {
                pos.x - x0 - cw
            } else {
                0.0
            };
            if dx < a {
                let h = (a * a - dx * dx).sqrt();
                c.push((pos.y - h, pos.y + h));
            }
        }
    }
    let mut gaps: Vec<Gap> = Vec::new();
    let mut by_col: Vec<Vec<usize>> = vec![Vec::new(); k_cols];
    for (col, c) in cover.iter_mut().enumerate() {
        c.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut top = f64::NEG_INFINITY;
        for &(lo, hi) in c.iter() {
            if top.is_finite() && lo - top >= p.min_gap {
                by_col[col].push(gaps.len());
                gaps.push(Gap {
                    col,
                    lo: top,
                    hi: lo,
                });
            }
            top = top.max(hi);
        }
    }
    // Union the gaps of neighbouring columns that overlap by min_gap.
    let mut parent: Vec<usize> = (0..gaps.len()).collect();
    for col in 0..k_cols.saturating_sub(1) {
        for &g in &by_col[col] {
            for &h in &by_col[col + 1] {
                let overlap = gaps[g].hi.min(gaps[h].hi) - gaps[g].lo.max(gaps[h].lo);
                if overlap >= p.min_gap {
                    let (rg, rh) = (find(&mut parent, g), find(&mut parent, h));
                    if rg != rh {
                        parent[rg.max(rh)] = rg.min(rh);
                    }
                }
            }
        }
    }
    // Components that touch both walls.
    let mut roots: Vec<usize> = Vec::new();
    for &g in &by_col[0] {
        let r = find(&mut parent, g);
        let touches_right = by_col[k_cols - 1]
            .clone()
            .into_iter()
            .any(|h| find(&mut parent, h) == r);
        if touches_right && !roots.contains(&r) {
            roots.push(r);
        }
    }
    let a_max = snap.radius.iter().copied().fold(0.0, f64::max);
    let mut cracks = Vec::new();
    for r in roots {
        let members: Vec<usize> = (0..gaps.len())
            .filter(|&g| find(&mut parent, g) == r)
            .collect();
        let mut per_col = vec![0.0; k_cols];
        let (mut ysum, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        for &g in &members {
            let gap = gaps[g];
            per_col[gap.col] += gap.hi - gap.lo;
            ysum += 0.5 * (gap.lo + gap.hi);
            lo = lo.min(gap.lo);
            hi = hi.max(gap.hi);
        }
        let y = ysum / members.len() as f64;
        let above = snap.pos.iter().filter(|q| q.y > y).count();
        let below = snap.len() - above;
        if above < p.min_disks_each_side || below < p.min_disks_each_side {
            continue;
        }
        let (mut m, mut mv) = (0.0, 0.0);
        for k in 0..snap.len() {
            if (snap.pos[k].y - y).abs() < 2.0 * a_max {
                m += snap.mass[k];
                mv += snap.mass[k] * snap.vel[k].y;
            }
        }
        cracks.push(Crack {
            y,
            y_lo: lo,
            y_hi: hi,
            width: per_col.iter().sum::<f64>() / k_cols as f64,
            min_width: per_col.iter().copied().fold(f64::INFINITY, f64::min),
            disks_above: above,
            disks_below: below,
            v_y: if m > 0.0 { mv / m } else { 0.0 },
        });
    }
    cracks.sort_by(|a, b| a.y.total_cmp(&b.y));
    cracks
}

/// The history of one crack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrackTrack {
    /// Track number, in order of first sighting from 0.
    pub id: usize,
    /// First sighting, s.
    pub t_first: f64,
    /// Last sighting, s.
    pub t_last: f64,
    /// Position at the first sighting, m.
    pub y_first: f64,
    /// Position at the last sighting, m.
    pub y_last: f64,
    /// Local velocity at the last sighting, m/s.
    pub v_last: f64,
    /// Largest width seen, m.
    pub max_width: f64,
    /// Number of samples it was seen in.
    pub samples: usize,
}

impl CrackTrack {
    /// Time between its first and last sighting, s.
    pub fn lifetime(&self) -> f64 {
        self.t_last - self.t_first
    }
}

/// Follows cracks from sample to sample (see the module docs).
#[derive(Debug, Clone)]
pub struct CrackTracker {
    tol: f64,
    tracks: Vec<CrackTrack>,
    open: Vec<usize>,
    last_t: f64,
}

impl CrackTracker {
    /// A tracker matching positions within `tol` m.
    pub fn new(tol: f64) -> Self {
        Self {
            tol,
            tracks: Vec::new(),
            open: Vec::new(),
            last_t: 0.0,
        }
    }

    /// Feeds the cracks found at time `t` (non-decreasing); returns the track
    /// id of each crack, in the order given.
    pub fn update(&mut self, t: f64, cracks: &[Crack]) -> Vec<usize> {
        let dt = t - self.last_t;
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (oi, &tr) in self.open.iter().enumerate() {
            let track = &self.tracks[tr];
            let predicted = track.y_last + track.v_last * dt;
            for (ci, c) in cracks.iter().enumerate() {
                let d = (c.y - predicted).abs();
                if d < self.tol {
                    pairs.push((d, oi, ci));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut crack_track: Vec<Option<usize>> = vec![None; cracks.len()];
        let mut used = vec![false; self.open.len()];
        for (_, oi, ci) in pairs {
            if !used[oi] && crack_track[ci].is_none() {
                used[oi] = true;
                crack_track[ci] = Some(self.open[oi]);
            }
        }
        let mut open = Vec::new();
        let mut ids = Vec::with_capacity(cracks.len());
        for (ci, c) in cracks.iter().enumerate() {
            let id = match crack_track[ci] {
                Some(id) => {
                    let tr = &mut self.tracks[id];
                    tr.t_last = t;
                    tr.y_last = c.y;
                    tr.v_last = c.v_y;
                    tr.max_width = tr.max_width.max(c.width);
                    tr.samples += 1;
                    id
                }
                None => {
                    let id = self.tracks.len();
                    self.tracks.push(CrackTrack {
                        id,
                        t_first: t,
                        t_last: t,
                        y_first: c.y,
                        y_last: c.y,
                        v_last: c.v_y,
                        max_width: c.width,
                        samples: 1,
                    });
                    id
                }
            };
            open.push(id);
            ids.push(id);
        }
        self.open = open;
        self.last_t = t;
        ids
    }

    /// Every track so far, by id.
    pub fn tracks(&self) -> &[CrackTrack] {
        &self.tracks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use scene::Vec2;

    const A: f64 = 0.5e-3;

    /// A triangular pile of `rows` rows of 10 disks of radius A in a pipe of
    /// width 21 A, with an extra vertical offset `gap(r)` applied to row r.
    fn pile(rows: usize, shift: impl Fn(usize, f64) -> f64) -> (Snapshot, Pipe) {
        let h = 3f64.sqrt() * A;
        let mut s = Snapshot::default();
        for r in 0..rows {
            let dx = if r % 2 == 0 { 0.0 } else { A };
            for c in 0..10 {
                let x = (2 * c + 1) as f64 * A + dx;
                s.id.push(s.id.len());
                s.pos.push(Vec2::new(x, A + r as f64 * h + shift(r, x)));
                s.vel.push(Vec2::new(0.0, -0.1));
                s.spin.push(0.0);
                s.radius.push(A);
                s.mass.push(1.0);
            }
        }
        (s, Pipe::new(0.0, 21.0 * A))
    }

    fn params() -> CrackParams {
        CrackParams::for_diameter(2.0 * A, 21.0 * A)
    }

    #[test]
    fn a_dense_pile_has_no_crack() {
        let (s, pipe) = pile(20, |_, _| 0.0);
        assert!(find_cracks(&s, &pipe, &params()).is_empty());
    }

    #[test]
    fn a_gap_across_the_pile_is_one_crack() {
        // Rows 10 and up lifted by g: rows overlap vertically by
        // 2A - sqrt(3) A = 0.268 A, so the opening between rows 9 and 10 is
        // g - 0.268 A, about 0.33 A = 0.16 d0 for g = 0.6 A: above h_min.
        let g = 0.6 * A;
        let (s, pipe) = pile(20, |r, _| if r >= 10 { g } else { 0.0 });
        let cracks = find_cracks(&s, &pipe, &params());
        assert_eq!(cracks.len(), 1, "{cracks:?}");
        let c = cracks[0];
        let h = 3f64.sqrt() * A;
        let opening = g - (2.0 * A - h);
        // Away from the walls each column is bounded by a full disk top and
        // bottom; in the two wall columns the shifted rows leave more room,
        // so the mean is a little larger than the opening and the narrowest
        // column is exactly the opening (1e-12: round-off).
        assert_relative_eq!(c.min_width, opening, max_relative = 1e-9);
        assert!(c.width >= opening && c.width < opening + 0.5 * A, "{c:?}");
        // The crack lies between the tops of row 9 and the bottoms of row 10.
        let top9 = A + 9.0 * h + A;
        let bottom10 = A + 10.0 * h + g - A;
        assert!(c.y > top9 - 1e-12 && c.y < bottom10 + 1e-12, "{c:?}");
        assert_eq!(c.disks_above, 100);
        assert_eq!(c.disks_below, 100);
        assert_relative_eq!(c.v_y, -0.1, max_relative = 1e-12);
    }

    #[test]
    fn a_tilted_crack_is_found() {
        // Lift the upper half by 0.6 A plus a tilt of 2 % across the pipe:
        // the opening moves by 0.02 * A per column width A, well within the
        // connection overlap.
        let (s, pipe) = pile(20, |r, x| if r >= 10 { 0.6 * A + 0.02 * x } else { 0.0 });
        assert_eq!(find_cracks(&s, &pipe, &params()).len(), 1);
    }

    #[test]
    fn a_hole_that_does_not_span_is_no_crack() {
        // Only the disks of the upper half in the left half of the pipe are
        // lifted: the opening stops in the middle.
        let (s, pipe) = pile(20, |r, x| {
            if r >= 10 && x < 10.0 * A {
                0.6 * A
            } else {
                0.0
            }
        });
        // Lifted disks overlap their right neighbours there; the detector
        // only looks at extents, so that does not matter for the test.
        assert!(find_cracks(&s, &pipe, &params()).is_empty());
    }

    #[test]
    fn a_loose_top_layer_is_no_crack() {
        // The top two rows (one layer reaching each wall: unshifted rows do
        // not reach into the right wall column, shifted ones not into the
        // left) float 2 A above the rest: 20 disks above the gap, fewer than
        // the two layers required (d0 = 2A, L = 21A gives
        // n_min = 2 * round(10.5) = 22).
        let (s, pipe) = pile(20, |r, _| if r >= 18 { 2.0 * A } else { 0.0 });
        assert!(find_cracks(&s, &pipe, &params()).is_empty());
        let mut loose = params();
        loose.min_disks_each_side = 20;
        assert_eq!(find_cracks(&s, &pipe, &loose).len(), 1);
    }

    fn crack(y: f64, v: f64, width: f64) -> Crack {
        Crack {
            y,
            y_lo: y - width / 2.0,
            y_hi: y + width / 2.0,
            width,
            min_width: width,
            disks_above: 100,
            disks_below: 100,
            v_y: v,
        }
    }

    #[test]
    fn tracker_follows_moving_cracks_and_ends_lost_ones() {
        let mut t = CrackTracker::new(0.5e-3);
        // Two cracks at 10 and 20 mm, both falling at 0.2 m/s.
        assert_eq!(
            t.update(1e-3, &[crack(10e-3, -0.2, 1e-4), crack(20e-3, -0.2, 1e-4)]),
            vec![0, 1]
        );
        // 1 ms later they are 0.2 mm lower (the prediction); the second one
        // has moved 0.3 mm more than predicted, still within tol; a new one
        // appears at 30 mm.
        let ids = t.update(
            2e-3,
            &[
                crack(9.8e-3, -0.2, 2e-4),
                crack(19.5e-3, -0.2, 1e-4),
                crack(30e-3, -0.2, 1e-4),
            ],
        );
        assert_eq!(ids, vec![0, 1, 2]);
        // Only the first survives; the third reappears too far away.
        let ids = t.update(3e-3, &[crack(9.6e-3, -0.2, 1e-4), crack(31e-3, -0.2, 1e-4)]);
        assert_eq!(ids, vec![0, 3]);
        let tr = t.tracks();
        assert_eq!(tr.len(), 4);
        assert_relative_eq!(tr[0].lifetime(), 2e-3, epsilon = 1e-15);
        assert_eq!(tr[0].samples, 3);
        assert_relative_eq!(tr[0].max_width, 2e-4);
        assert_relative_eq!(tr[1].lifetime(), 1e-3, epsilon = 1e-15);
        assert_eq!(tr[2].samples, 1);
        assert_eq!(tr[2].lifetime(), 0.0);
    }

    #[test]
    fn tracker_matches_nearest_first() {
        let mut t = CrackTracker::new(1e-3);
        t.update(0.0, &[crack(10e-3, 0.0, 1e-4), crack(10.6e-3, 0.0, 1e-4)]);
        // One crack between them, nearer the second: it continues track 1;
        // track 0 ends.
        assert_eq!(t.update(1e-3, &[crack(10.5e-3, 0.0, 1e-4)]), vec![1]);
    }
}
