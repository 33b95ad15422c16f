//! A hash grid of square cells over indexed points: the neighbour search of
//! the scene's overlap checks and of the packing generator.
//!
//! Cells are keyed by `floor((p - origin) / cell)` per axis and stored in a
//! hash map, so the grid costs memory only where points are. It is only ever
//! looked up (never iterated in hash order where order could matter): the
//! neighbours of a point come in a fixed order, rows of cells bottom-up,
//! cells left to right, members in insertion order. A periodic direction
//! (the scene's `periodic`) wraps its cell index, so the cells around a point
//! near one edge include those at the other.

use crate::{Scene, Vec2};
use std::collections::HashMap;

/// A hash grid of indices, cells of side `cell`.
pub(crate) struct HashGrid {
    origin: Vec2,
    cell: f64,
    /// Cells per direction where the domain wraps, `None` where it does not.
    wrap: [Option<i64>; 2],
    cells: HashMap<(i64, i64), Vec<usize>>,
}

impl HashGrid {
    /// An empty grid of cell side `cell` (m), cells counted from the origin,
    /// no direction wrapped.
    pub(crate) fn new(cell: f64) -> Self {
        Self {
            origin: Vec2::ZERO,
            cell,
            wrap: [None, None],
            cells: HashMap::new(),
        }
    }

    /// An empty grid over the scene's domain: cells counted from its lower
    /// corner, wrapped in its periodic directions (at least one cell each).
    pub(crate) fn over(scene: &Scene, cell: f64) -> Self {
        let size = scene.domain.size();
        let count = |len: f64| ((len / cell).floor() as i64).max(1);
        Self {
            origin: scene.domain.min,
            cell,
            wrap: [
                scene.periodic.x.then(|| count(size.x)),
                scene.periodic.y.then(|| count(size.y)),
            ],
            cells: HashMap::new(),
        }
    }

    /// The cell side, m.
    pub(crate) fn cell(&self) -> f64 {
        self.cell
    }

    fn wrapped(&self, (cx, cy): (i64, i64)) -> (i64, i64) {
        (
            self.wrap[0].map_or(cx, |n| cx.rem_euclid(n)),
            self.wrap[1].map_or(cy, |n| cy.rem_euclid(n)),
        )
    }

    /// The key of the cell holding `p`.
    pub(crate) fn key(&self, p: Vec2) -> (i64, i64) {
        let rel = p - self.origin;
        self.wrapped((
            (rel.x / self.cell).floor() as i64,
            (rel.y / self.cell).floor() as i64,
        ))
    }

    /// Files index `k` at point `p`.
    pub(crate) fn insert(&mut self, k: usize, p: Vec2) {
        let key = self.key(p);
        self.cells.entry(key).or_default().push(k);
    }

    /// The indices in the `(2 reach + 1)^2` cells around the one holding `p`,
    /// in the fixed order of the module header, into `out` (cleared first).
    pub(crate) fn near(&self, p: Vec2, reach: i64, out: &mut Vec<usize>) {
        self.near_key(self.key(p), reach, out);
    }

    /// [`HashGrid::near`] around the cell with key `key`.
    pub(crate) fn near_key(&self, (cx, cy): (i64, i64), reach: i64, out: &mut Vec<usize>) {
        out.clear();
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                if let Some(m) = self.cells.get(&self.wrapped((cx + dx, cy + dy))) {
                    out.extend_from_slice(m);
                }
            }
        }
    }

    /// The occupied cells and their members, in hash order: for callers
    /// whose result does not depend on the order (a minimum, a count).
    pub(crate) fn occupied(&self) -> impl Iterator<Item = ((i64, i64), &[usize])> {
        self.cells.iter().map(|(&k, m)| (k, m.as_slice()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rect;

    #[test]
    fn neighbours_in_a_fixed_order() {
        let mut g = HashGrid::new(1.0);
        // Filed out of order; found rows bottom-up, left to right, and
        // members of one cell in insertion order.
        g.insert(0, Vec2::new(1.5, 1.5));
        g.insert(1, Vec2::new(0.5, 0.5));
        g.insert(2, Vec2::new(1.2, 0.5));
        g.insert(3, Vec2::new(1.7, 1.2));
        g.insert(4, Vec2::new(3.5, 0.5)); // two cells away: not a neighbour
        let mut out = Vec::new();
        g.near(Vec2::new(1.5, 1.5), 1, &mut out);
        assert_eq!(out, vec![1, 2, 0, 3]);
        g.near(Vec2::new(1.5, 1.5), 2, &mut out);
        assert_eq!(out, vec![1, 2, 4, 0, 3]);
    }

    #[test]
    fn periodic_directions_wrap() {
        let mut scene = Scene::new(Rect::new(Vec2::new(-1.0, 0.0), Vec2::new(3.0, 4.0)));
        scene.periodic.x = true;
        let mut g = HashGrid::over(&scene, 1.0);
        // Cells are counted from the domain's corner (x = -1): the point at
        // x = 2.9 is in the last of the four columns, next to the first.
        g.insert(7, Vec2::new(2.9, 2.5));
        assert_eq!(g.key(Vec2::new(2.9, 2.5)), (3, 2));
        let mut out = Vec::new();
        g.near(Vec2::new(-0.9, 2.5), 1, &mut out);
        assert_eq!(out, vec![7]);
        // Not wrapped vertically.
        g.near(Vec2::new(2.9, 0.5), 1, &mut out);
        assert!(out.is_empty());
    }
}
