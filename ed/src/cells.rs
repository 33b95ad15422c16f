//! The cell list: a uniform grid over the scene's domain (the engine keeps
//! the members of each cell in fixed slots, `engine/slots.rs`).
//!
//! Cells are at least one largest diameter wide in each direction, so any
//! two disks in contact sit in the same or in adjacent cells (the 3 x 3
//! stencil). In a periodic direction the grid tiles the periodic length
//! exactly and wraps; a neighbour across the boundary comes with the image
//! shift (a multiple of the period) to add to its position, which also makes
//! grids only two cells across correct (the two neighbours are the same
//! cell seen through different images). In an open direction the first and
//! last rows (columns) extend to infinity, so disks may fly above the top of
//! a pipe or below its bottom without leaving the grid.
//!
//! Membership is logical: a disk changes cell only at its cell-crossing
//! events (the engine predicts them with [`crate::predict::interval_exit`]
//! on [`Grid::bounds`]), never by re-binning positions.

use scene::Vec2;

/// Marks the end of a list.
pub(crate) const NONE: u32 = u32::MAX;

/// Grid geometry.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    origin: Vec2,
    width: Vec2,
    /// Cell boundaries per axis, `n + 1` each: `edges[a][k]` and
    /// `edges[a][k + 1]` bound cell `k` (infinite at open ends).
    edges: [Vec<f64>; 2],
    /// Cells per direction.
    pub n: [usize; 2],
    periodic: [bool; 2],
    period: Vec2,
}

/// A cell as (column, row).
pub(crate) type Coords = [usize; 2];

impl Grid {
    /// A grid over `[min, max]` with cells at least `min_cell` wide, and at
    /// most about `max_cells` cells (wider cells then).
    pub fn new(min: Vec2, max: Vec2, periodic: [bool; 2], min_cell: f64, max_cells: usize) -> Self {
        let size = max - min;
        let count = |len: f64, cell: f64| -> usize {
            if cell > 0.0 {
                ((len / cell).floor() as usize).clamp(1, 1 << 20)
            } else {
                1
            }
        };
        let mut cell = min_cell;
        let mut n = [count(size.x, cell), count(size.y, cell)];
        while n[0] * n[1] > max_cells.max(1) {
            cell *= 1.25;
            n = [count(size.x, cell), count(size.y, cell)];
        }
        let width = Vec2::new(size.x / n[0] as f64, size.y / n[1] as f64);
        let edges = [0, 1].map(|a| {
            (0..=n[a])
                .map(|k| {
                    if k == n[a] {
                        if periodic[a] {
                            min[a] + size[a]
                        } else {
                            f64::INFINITY
                        }
                    } else if k == 0 && !periodic[a] {
                        f64::NEG_INFINITY
                    } else {
                        min[a] + k as f64 * width[a]
                    }
                })
                .collect()
        });
        Self {
            origin: min,
            width,
            edges,
            n,
            periodic,
            period: size,
        }
    }

    /// The width of a cell along x and y, m (edge cells of an open side
    /// reach to infinity beyond it).
    pub fn cell_width(&self) -> Vec2 {
        self.width
    }

    /// Total number of cells.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1]
    }

    /// Linear index of a cell.
    #[inline]
    pub fn index(&self, c: Coords) -> usize {
        c[1] * self.n[0] + c[0]
    }

    /// The 3 x 3 stencil around `c` as a block, if none of it wraps or
    /// falls off an edge (the common case, no image shifts needed; `None`
    /// near the edges): its first (lowest) cell and the row stride, so
    /// that its cells are `first + r * stride + k` for rows `r` and
    /// columns `k` in `0..3` (row by row, each from left to right: the
    /// scan order).
    #[inline]
    pub fn interior_block(&self, c: Coords) -> Option<(usize, usize)> {
        let [nx, ny] = self.n;
        if c[0] == 0 || c[1] == 0 || c[0] + 1 >= nx || c[1] + 1 >= ny {
            return None;
        }
        Some((self.index(c) - nx - 1, nx))
    }

    /// Wraps a position into the periodic cell in periodic directions.
    pub fn wrap(&self, mut p: Vec2) -> Vec2 {
        for a in 0..2 {
            if self.periodic[a] {
                let (lo, len) = (self.origin[a], self.period[a]);
                let mut x = lo + (p[a] - lo).rem_euclid(len);
                if x >= lo + len {
                    x = lo;
                }
                p[a] = x;
            }
        }
        p
    }

    /// The cell containing position `p` (already wrapped); open directions
    /// clamp to the unbounded edge cells.
    pub fn coords_of(&self, p: Vec2) -> Coords {
        let mut c = [0; 2];
        for (a, ca) in c.iter_mut().enumerate() {
            let k = ((p[a] - self.origin[a]) / self.width[a]).floor();
            *ca = if k <= 0.0 {
                0
            } else {
                (k as usize).min(self.n[a] - 1)
            };
        }
        c
    }

    /// Bounds `[lo, hi)` of cell `k` along axis `a` (infinite at open edges;
    /// the last periodic cell ends exactly at the period).
    #[inline]
    pub fn bounds(&self, a: usize, k: usize) -> (f64, f64) {
        // One range check for both edges.
        let e = &self.edges[a][k..k + 2];
        (e[0], e[1])
    }

    /// Steps one cell from `k` along axis `a` (`forward`: towards larger
    /// coordinates). Returns the new index and the image shift (0 or
    /// `+-period`) to add to positions seen from `k`; `None` past an open edge.
    #[inline]
    pub fn step(&self, a: usize, k: usize, forward: bool) -> Option<(usize, f64)> {
        let n = self.n[a];
        if forward {
            if k + 1 < n {
                Some((k + 1, 0.0))
            } else if self.periodic[a] {
                Some((0, self.period[a]))
            } else {
                None
            }
        } else if k > 0 {
            Some((k - 1, 0.0))
        } else if self.periodic[a] {
            Some((n - 1, -self.period[a]))
        } else {
            None
        }
    }

    /// The cell at offset `d` in `{-1, 0, 1}` along axis `a` from `k`, with
    /// its image shift; `None` past an open edge.
    #[inline]
    pub fn offset(&self, a: usize, k: usize, d: i32) -> Option<(usize, f64)> {
        match d {
            0 => Some((k, 0.0)),
            1 => self.step(a, k, true),
            _ => self.step(a, k, false),
        }
    }

    /// The image shift bringing `p` (at most one period outside) back into
    /// the periodic cell: `+-period` along periodic axes where `p` is out,
    /// else 0. Subtract it from the position.
    pub fn image_shift(&self, p: Vec2) -> Vec2 {
        let mut s = Vec2::ZERO;
        for a in 0..2 {
            if self.periodic[a] {
                if p[a] >= self.edges[a][self.n[a]] {
                    s[a] = self.period[a];
                } else if p[a] < self.edges[a][0] {
                    s[a] = -self.period[a];
                }
            }
        }
        s
    }

    /// The period vector (domain size) along periodic axes.
    pub fn period(&self, a: usize) -> f64 {
        self.period[a]
    }

    /// Whether axis `a` is periodic.
    pub fn is_periodic(&self, a: usize) -> bool {
        self.periodic[a]
    }

    /// Every field, verbatim (engine checkpoints).
    pub fn to_parts(&self) -> GridParts {
        GridParts {
            origin: self.origin.to_array(),
            width: self.width.to_array(),
            edges: self.edges.clone(),
            n: self.n.map(|k| k as u64),
            periodic: self.periodic,
            period: self.period.to_array(),
        }
    }

    /// The grid [`Grid::to_parts`] took apart; `None` if the parts do not
    /// describe a grid (counts of zero, edge lists of the wrong length, or
    /// more cells than addressable).
    pub fn from_parts(p: &GridParts) -> Option<Self> {
        let n = p.n.map(|k| usize::try_from(k).ok());
        let n = [n[0]?, n[1]?];
        if n[0] == 0 || n[1] == 0 || n[0].checked_mul(n[1])? > u32::MAX as usize / 2 {
            return None;
        }
        if p.edges[0].len() != n[0] + 1 || p.edges[1].len() != n[1] + 1 {
            return None;
        }
        Some(Self {
            origin: Vec2::from_array(p.origin),
            width: Vec2::from_array(p.width),
            edges: p.edges.clone(),
            n,
            periodic: p.periodic,
            period: Vec2::from_array(p.period),
        })
    }
}

/// A [`Grid`]'s fields as plain numbers (engine checkpoints).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct GridParts {
    pub origin: [f64; 2],
    pub width: [f64; 2],
    pub edges: [Vec<f64>; 2],
    pub n: [u64; 2],
    pub periodic: [bool; 2],
    pub period: [f64; 2],
}

/// Singly linked membership lists, one per cell (the engine keeps its own
/// cell slots; these serve fresh binnings such as
/// [`crate::Engine::check`]).
#[derive(Debug, Clone)]
pub(crate) struct Lists {
    pub head: Vec<u32>,
    pub next: Vec<u32>,
}

impl Lists {
    pub fn new(n_cells: usize, n_particles: usize) -> Self {
        Self {
            head: vec![NONE; n_cells],
            next: vec![NONE; n_particles],
        }
    }

    /// Puts particle `i` at the front of cell `c`'s list.
    pub fn insert(&mut self, c: usize, i: usize) {
        self.next[i] = self.head[c];
        self.head[c] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_grid_tiles_and_wraps() {
        let g = Grid::new(Vec2::ZERO, Vec2::new(10.0, 5.0), [true, false], 1.5, 1000);
        assert_eq!(g.n, [6, 3]);
        assert_eq!(g.bounds(0, 5).1, 10.0);
        assert_eq!(g.step(0, 5, true), Some((0, 10.0)));
        assert_eq!(g.step(0, 0, false), Some((5, -10.0)));
        // Open in y: edges unbounded, no step past them.
        assert_eq!(g.bounds(1, 0).0, f64::NEG_INFINITY);
        assert_eq!(g.bounds(1, 2).1, f64::INFINITY);
        assert_eq!(g.step(1, 2, true), None);
        assert_eq!(g.coords_of(Vec2::new(9.99, 100.0)), [5, 2]);
        assert_eq!(g.coords_of(Vec2::new(0.0, -100.0)), [0, 0]);
        assert_eq!(g.wrap(Vec2::new(-1e-17, 0.0)).x, 0.0);
        assert_eq!(g.wrap(Vec2::new(12.5, 0.0)).x, 2.5);
    }

    #[test]
    fn interior_block_is_the_stencil() {
        let g = Grid::new(Vec2::ZERO, Vec2::new(10.0, 5.0), [true, true], 1.0, 1000);
        let [nx, ny] = g.n;
        for cy in 0..ny {
            for cx in 0..nx {
                let block = g.interior_block([cx, cy]);
                let inside = cx > 0 && cy > 0 && cx + 1 < nx && cy + 1 < ny;
                assert_eq!(block.is_some(), inside, "cell ({cx}, {cy})");
                if let Some((first, stride)) = block {
                    // Row by row, left to right: the offsets of the stencil.
                    let cells: Vec<usize> =
                        (0..9).map(|q| first + (q / 3) * stride + q % 3).collect();
                    let want: Vec<usize> = [-1i64, 0, 1]
                        .iter()
                        .flat_map(|&dy| {
                            [-1i64, 0, 1].map(|dx| {
                                g.index([(cx as i64 + dx) as usize, (cy as i64 + dy) as usize])
                            })
                        })
                        .collect();
                    assert_eq!(cells, want);
                }
            }
        }
    }

    #[test]
    fn grid_respects_the_cell_budget() {
        let g = Grid::new(
            Vec2::ZERO,
            Vec2::new(1000.0, 1000.0),
            [false, false],
            1.0,
            1000,
        );
        assert!(g.len() <= 1000 && g.len() > 400);
    }

    #[test]
    fn lists_insert() {
        let mut l = Lists::new(2, 4);
        for i in 0..4 {
            l.insert(i % 2, i);
        }
        let collect = |l: &Lists, c: usize| {
            let mut v = vec![];
            let mut k = l.head[c];
            while k != NONE {
                v.push(k);
                k = l.next[k as usize];
            }
            v
        };
        assert_eq!(collect(&l, 0), vec![2, 0]);
        assert_eq!(collect(&l, 1), vec![3, 1]);
    }
}
