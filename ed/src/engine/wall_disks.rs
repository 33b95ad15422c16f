//! Wall disks: the immobile disks of rough walls (`scene::WallDisk`).
//!
//! A wall disk is a partner of infinite mass and moment of inertia that
//! never moves and never spins (docs/model.md section 3, "walls made of fixed
//! disks"): the collision is Walton's wall rule ([`crate::rules::wall`],
//! `m_ij = m_i`, `a_j w_j = 0`) with the normal `n = (r_i - r_k) / |r_i -
//! r_k|` from the wall disk's centre to the disk's, and the material of the
//! wall the disk lines (after [`crate::Engine::set_materials`]); the TC model
//! treats it as it treats a flat wall (docs/model.md section 4: only the
//! moving disk's last collision counts). Observers see the collision as
//! `Partner::Wall(wall)`, the wall the disk lines.
//!
//! Prediction: without gravity the relative motion is a line and the pair
//! root serves; with gravity the contact time solves a quartic,
//! [`crate::predict::fixed_disk_time_within`].
//!
//! Neighbour search: the grid's cells are at least `a_max + b_max` wide
//! (largest moving plus largest wall radius) besides `2 a_max`, so a disk
//! touching a wall disk sits in the same or an adjacent cell. Each cell
//! holds a static list (compressed rows: `start`, `items`) of the wall
//! disks whose wrapped centre lies in it, built once at [`crate::Engine::new`] and
//! again when a wall is removed (its wall disks go with it). The full
//! neighbour scan and the crossing's partial scan read the lists of the
//! cells they visit; a scene without wall disks skips them on one
//! predictable branch.
//!
//! This module holds the wall disks and their lists; the engine's side is
//! where each role lives: the scan (`scan.rs`), the collision
//! (`collide.rs`) and the overlap check (`check.rs`).

use scene::Scene;

use crate::cells::Grid;

/// The engine's wall disks and their per-cell lists.
#[derive(Debug, Clone, Default)]
pub(super) struct WallDisks {
    /// Every wall disk of the scene, centres wrapped into the periodic
    /// cell; never changed after [`crate::Engine::new`].
    pub disks: Vec<scene::WallDisk>,
    /// `items[start[c]..start[c + 1]]` are the wall disks of cell `c` (only
    /// those of active walls).
    pub start: Vec<u32>,
    /// Wall-disk indices, by cell.
    pub items: Vec<u32>,
}

impl WallDisks {
    /// Takes the scene's wall disks (wrapped) and builds the lists.
    pub fn new(
        disks: &[scene::WallDisk],
        grid: &Grid,
        wall_active: impl Fn(usize) -> bool,
    ) -> Self {
        let wrapped = disks
            .iter()
            .map(|d| scene::WallDisk {
                pos: grid.wrap(d.pos),
                ..*d
            })
            .collect();
        Self::from_wrapped(wrapped, grid, wall_active)
    }

    /// Takes wall disks already wrapped (a checkpoint's) as they are.
    pub fn from_wrapped(
        disks: Vec<scene::WallDisk>,
        grid: &Grid,
        wall_active: impl Fn(usize) -> bool,
    ) -> Self {
        let mut w = WallDisks {
            disks,
            start: Vec::new(),
            items: Vec::new(),
        };
        w.rebuild(grid, wall_active);
        w
    }

    /// Rebuilds the lists from the disks of the active walls (counting
    /// sort by cell, wall-disk order kept inside a cell: deterministic).
    pub fn rebuild(&mut self, grid: &Grid, wall_active: impl Fn(usize) -> bool) {
        let cells: Vec<Option<usize>> = self
            .disks
            .iter()
            .map(|d| wall_active(d.wall).then(|| grid.index(grid.coords_of(d.pos))))
            .collect();
        if cells.iter().all(Option::is_none) {
            self.start.clear();
            self.items.clear();
            return;
        }
        let mut start = vec![0u32; grid.len() + 1];
        for c in cells.iter().flatten() {
            start[c + 1] += 1;
        }
        for c in 0..grid.len() {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[grid.len()] as usize];
        for (k, c) in cells.iter().enumerate() {
            if let Some(c) = *c {
                items[fill[c] as usize] = k as u32;
                fill[c] += 1;
            }
        }
        self.start = start;
        self.items = items;
    }

    /// Whether any wall disk takes part (the scans' one branch).
    #[inline]
    pub fn any(&self) -> bool {
        !self.items.is_empty()
    }

    /// The wall disks of cell `c`.
    #[inline]
    pub fn in_cell(&self, c: usize) -> &[u32] {
        match (self.start.get(c), self.start.get(c + 1)) {
            (Some(&a), Some(&b)) => &self.items[a as usize..b as usize],
            _ => &[],
        }
    }
}

/// The smallest cell width that keeps every contact within the 3 x 3
/// stencil: `2 a_max` for disk pairs, `a_max + b_max` for wall disks.
pub(super) fn min_cell(scene: &Scene) -> f64 {
    let a = scene.max_radius();
    let b = scene
        .wall_disks
        .iter()
        .map(|d| d.radius())
        .fold(0.0, f64::max);
    (2.0 * a).max(a + b)
}
