//! Cracks: open separations that cut the falling pile from one side wall to
//! the other into an upper and a lower dense part.
//!
//! Definition (stated again in `docs/pipe-fall.md`). Two disks are *joined*
//! when their surfaces are closer than the clearance `h` (default
//! `0.05 d0`): `|r_i - r_j| - a_i - a_j < h`; a disk *touches* a wall when
//! its surface is closer than `h` to the wall line. The connected
//! components of the joined graph are *clusters*. A cluster *spans* the
//! pipe when it touches both walls and holds at least `n_min` disks
//! (default two layers, `2 round(L / d0)`), so single loose disks and the
//! dilute top and bottom of the pile never count. A **crack** is the
//! separation between two spanning clusters that follow each other in
//! height: each of them is a connected chain from wall to wall, so the one
//! lies entirely above the other, and since no disk of the one comes within
//! `h` of a disk of the other, a free path of clearance at least `h` runs
//! between them from wall to wall (past any small cluster in between, which
//! is itself `h` away from both). The path need not be straight or
//! horizontal: along the rows of a triangular packing it zig-zags between
//! nested disks, whose surface gap is `sqrt(3)/2` times their vertical
//! separation.
//!
//! Measures of a crack, with the pipe width cut into `K = round(L / c)`
//! columns (default `c = d0 / 2`), disks assigned to the column of their
//! centre, and the *window* of a column being the column and its two
//! neighbours (1.5 `d0` wide by default, so it always holds the disks of
//! both faces of the crack): in each window that holds disks of both
//! clusters, the *top* of the lower cluster (highest disk top `y + a`), the
//! *bottom* of the upper one (lowest disk bottom `y - a`), and the
//! *opening*: the smallest surface gap between a lower-cluster disk and an
//! upper-cluster disk of the window. The crack's *position* is the mean over
//! windows of the midpoint between top and bottom, its *width* the mean
//! opening, its *narrowest width* the smallest opening (at least `h` by
//! construction); `y_lo` and `y_hi` are the lowest top and the highest
//! bottom.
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
use std::collections::HashMap;

/// Parameters of the crack detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrackParams {
    /// Column width `c` of the measures, m (default `d0 / 2`).
    pub column_width: f64,
    /// Clearance `h`, m (default `0.05 d0`).
    pub min_gap: f64,
    /// Smallest spanning cluster, `n_min` disks.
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
    /// Mean over columns of the midpoint between the lower cluster's top and
    /// the upper cluster's bottom, m.
    pub y: f64,
    /// Lowest top of the lower cluster over the columns, m.
    pub y_lo: f64,
    /// Highest bottom of the upper cluster over the columns, m.
    pub y_hi: f64,
    /// Mean over columns of the opening (smallest surface gap), m.
    pub width: f64,
    /// Smallest opening, m.
    pub min_width: f64,
    /// Disks in the spanning cluster above.
    pub disks_above: usize,
    /// Disks in the spanning cluster below.
    pub disks_below: usize,
    /// Mass-weighted mean `v_y` of the disks whose centre is within `2 a_max`
    /// of `y`, m/s (0 if there are none).
    pub v_y: f64,
}

fn find(parent: &mut [usize], mut k: usize) -> usize {
    while parent[k] != k {
        parent[k] = parent[parent[k]];
        k = parent[k];
    }
    k
}

/// Clusters of joined disks: the cluster index of each disk (by snapshot
/// position) and the number of clusters.
fn clusters(snap: &Snapshot, h: f64) -> (Vec<usize>, usize) {
    let n = snap.len();
    let a_max = snap.radius.iter().copied().fold(0.0, f64::max);
    let cell = (2.0 * a_max + h).max(f64::MIN_POSITIVE);
    let key = |k: usize| {
        let p = snap.pos[k];
        ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64)
    };
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for k in 0..n {
        grid.entry(key(k)).or_default().push(k);
    }
    let mut parent: Vec<usize> = (0..n).collect();
    for i in 0..n {
        let (cx, cy) = key(i);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(others) = grid.get(&(cx + dx, cy + dy)) else {
                    continue;
                };
                for &j in others {
                    if j > i
                        && (snap.pos[i] - snap.pos[j]).length() - snap.radius[i] - snap.radius[j]
                            < h
                    {
                        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                        if ri != rj {
                            parent[ri.max(rj)] = ri.min(rj);
                        }
                    }
                }
            }
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut count = 0;
    let mut of = vec![0; n];
    for (k, slot) in of.iter_mut().enumerate() {
        let r = find(&mut parent, k);
        if label[r] == usize::MAX {
            label[r] = count;
            count += 1;
        }
        *slot = label[r];
    }
    (of, count)
}

/// Finds the cracks of a snapshot (see the module docs), lowest first.
pub fn find_cracks(snap: &Snapshot, pipe: &Pipe, p: &CrackParams) -> Vec<Crack> {
    let n = snap.len();
    if n == 0 {
        return Vec::new();
    }
    let h = p.min_gap;
    let (of, count) = clusters(snap, h);
    let mut size = vec![0usize; count];
    let mut left = vec![false; count];
    let mut right = vec![false; count];
    let mut ysum = vec![0.0; count];
    for (k, &c) in of.iter().enumerate() {
        let (x, a) = (snap.pos[k].x, snap.radius[k]);
        size[c] += 1;
        ysum[c] += snap.pos[k].y;
        left[c] |= x - a - pipe.x_left < h;
        right[c] |= pipe.x_right - x - a < h;
    }
    let mut spanning: Vec<usize> = (0..count)
        .filter(|&c| left[c] && right[c] && size[c] >= p.min_disks_each_side.max(1))
        .collect();
    spanning.sort_by(|&a, &b| (ysum[a] / size[a] as f64).total_cmp(&(ysum[b] / size[b] as f64)));

    let k_cols = ((pipe.width() / p.column_width).round() as usize).max(1);
    let cw = pipe.width() / k_cols as f64;
    let col = |x: f64| (((x - pipe.x_left) / cw).floor().max(0.0) as usize).min(k_cols - 1);
    let a_max = snap.radius.iter().copied().fold(0.0, f64::max);
    let mut cracks = Vec::new();
    for w in spanning.windows(2) {
        let (lower, upper) = (w[0], w[1]);
        // Disks of each cluster by column.
        let mut lo_cols: Vec<Vec<usize>> = vec![Vec::new(); k_cols];
        let mut up_cols: Vec<Vec<usize>> = vec![Vec::new(); k_cols];
        for k in 0..n {
            if of[k] == lower {
                lo_cols[col(snap.pos[k].x)].push(k);
            } else if of[k] == upper {
                up_cols[col(snap.pos[k].x)].push(k);
            }
        }
        let (mut mid_sum, mut open_sum, mut cols_used) = (0.0, 0.0, 0usize);
        let (mut y_lo, mut y_hi, mut narrowest) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
        for c in 0..k_cols {
            let window = c.saturating_sub(1)..=(c + 1).min(k_cols - 1);
            let lo: Vec<usize> = window
                .clone()
                .flat_map(|cc| lo_cols[cc].iter().copied())
                .collect();
            let up: Vec<usize> = window.flat_map(|cc| up_cols[cc].iter().copied()).collect();
            if lo.is_empty() || up.is_empty() {
                continue;
            }
            let top = lo
                .iter()
                .map(|&k| snap.pos[k].y + snap.radius[k])
                .fold(f64::NEG_INFINITY, f64::max);
            let bottom = up
                .iter()
                .map(|&k| snap.pos[k].y - snap.radius[k])
                .fold(f64::INFINITY, f64::min);
            // Only the disks near the crack faces can give the smallest gap.
            let face_lo: Vec<usize> = lo
                .into_iter()
                .filter(|&k| snap.pos[k].y > top - 4.0 * a_max)
                .collect();
            let face_up: Vec<usize> = up
                .into_iter()
                .filter(|&k| snap.pos[k].y < bottom + 4.0 * a_max)
                .collect();
            let mut opening = f64::INFINITY;
            for &i in &face_lo {
                for &j in &face_up {
                    let gap =
                        (snap.pos[i] - snap.pos[j]).length() - snap.radius[i] - snap.radius[j];
                    opening = opening.min(gap);
                }
            }
            mid_sum += 0.5 * (top + bottom);
            open_sum += opening;
            cols_used += 1;
            y_lo = y_lo.min(top);
            y_hi = y_hi.max(bottom);
            narrowest = narrowest.min(opening);
        }
        if cols_used == 0 {
            continue;
        }
        let y = mid_sum / cols_used as f64;
        let (mut m, mut mv) = (0.0, 0.0);
        for k in 0..n {
            if (snap.pos[k].y - y).abs() < 2.0 * a_max {
                m += snap.mass[k];
                mv += snap.mass[k] * snap.vel[k].y;
            }
        }
        cracks.push(Crack {
            y,
            y_lo,
            y_hi,
            width: open_sum / cols_used as f64,
            min_width: narrowest,
            disks_above: size[upper],
            disks_below: size[lower],
            v_y: if m > 0.0 { mv / m } else { 0.0 },
        });
    }
    cracks
}

/// The history of one crack.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// Follows cracks from sample to sample (see the module docs). Serde
/// serializable, so a run's checkpoint can carry it.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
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

    /// How many tracks were seen for at least `min_s` seconds (a
    /// picosecond's round-off of the sample times allowed).
    pub fn lasting(&self, min_s: f64) -> usize {
        self.tracks
            .iter()
            .filter(|tr| tr.lifetime() >= min_s - 1e-12)
            .count()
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
        // Rows 10 and up lifted by g = 0.6 A: the nested disks of rows 9 and
        // 10 (horizontal offset A, vertical sqrt(3) A + g) then have a
        // surface gap sqrt(A^2 + (sqrt(3) A + g)^2) - 2A = 0.537 A =
        // 0.27 d0, above the 0.05 d0 clearance; within each half every disk
        // touches its neighbours.
        let g = 0.6 * A;
        let (s, pipe) = pile(20, |r, _| if r >= 10 { g } else { 0.0 });
        let cracks = find_cracks(&s, &pipe, &params());
        assert_eq!(cracks.len(), 1, "{cracks:?}");
        let c = cracks[0];
        let h = 3f64.sqrt() * A;
        let gap = (A * A + (h + g) * (h + g)).sqrt() - 2.0 * A;
        // The narrowest opening is that nested gap (1e-9: round-off of a
        // difference of millimetre lengths). Away from the walls every
        // window (1.5 d0) holds a nested pair, so its opening is the same;
        // the two wall windows are only two columns wide and may hold only
        // the disks of rows 8 and 10 straight above each other, gap
        // 2 sqrt(3) A + g - 2 A, which bounds how much they raise the mean
        // over the 21 windows.
        assert_relative_eq!(c.min_width, gap, max_relative = 1e-9);
        let stacked = 2.0 * 3f64.sqrt() * A + g - 2.0 * A;
        assert!(c.width >= gap * (1.0 - 1e-9), "{c:?}");
        assert!(
            c.width <= (19.0 * gap + 2.0 * stacked) / 21.0 * (1.0 + 1e-9),
            "{c:?}"
        );
        // The crack lies between the tops of row 9 and the bottoms of row
        // 10, which interlock: top9 = A + 9h + A, bottom10 = A + 10h + g - A
        // in every window but the two at the walls, which may see row 8's
        // top (h lower) or row 11's bottom (h higher).
        let top9 = A + 9.0 * h + A;
        let bottom10 = A + 10.0 * h + g - A;
        let mid = 0.5 * (top9 + bottom10);
        assert!((c.y - mid).abs() <= 2.0 / 21.0 * h, "{c:?}");
        assert!(
            c.y_lo >= top9 - h - 1e-12 && c.y_lo <= top9 + 1e-12,
            "{c:?}"
        );
        assert!(
            c.y_hi <= bottom10 + h + 1e-12 && c.y_hi >= bottom10 - 1e-12,
            "{c:?}"
        );
        assert_eq!(c.disks_above, 100);
        assert_eq!(c.disks_below, 100);
        assert_relative_eq!(c.v_y, -0.1, max_relative = 1e-12);
    }

    #[test]
    fn a_crack_narrower_than_the_clearance_is_not_one() {
        // Lifted by 0.04 A: the nested gap is about 0.87 * 0.04 A = 0.017 d0,
        // below the 0.05 d0 clearance, so the two halves stay joined.
        let (s, pipe) = pile(20, |r, _| if r >= 10 { 0.04 * A } else { 0.0 });
        assert!(find_cracks(&s, &pipe, &params()).is_empty());
        let mut fine = params();
        fine.min_gap = 0.01 * 2.0 * A;
        assert_eq!(find_cracks(&s, &pipe, &fine).len(), 1);
    }

    #[test]
    fn two_gaps_are_two_cracks_lowest_first() {
        let (s, pipe) = pile(30, |r, _| match r {
            0..=9 => 0.0,
            10..=19 => 0.6 * A,
            _ => 1.6 * A,
        });
        let c = find_cracks(&s, &pipe, &params());
        assert_eq!(c.len(), 2, "{c:?}");
        assert!(c[0].y < c[1].y);
        assert!(c[1].width > c[0].width);
        assert_eq!(
            (c[0].disks_below, c[0].disks_above, c[1].disks_above),
            (100, 100, 100)
        );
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
        // The top two rows (an unshifted row touches only the left wall, a
        // shifted one only the right) float 2 A above the rest: a spanning
        // cluster of 20 disks, fewer than the two layers required (d0 = 2A,
        // L = 21A gives n_min = 2 * round(10.5) = 22).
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
