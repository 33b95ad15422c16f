//! Wall disks: the immobile disks of rough walls (`scene::WallDisk`).
//!
//! A wall disk is a partner of infinite mass and moment of inertia that
//! never moves and never spins (docs/model.md section 3, "walls made of fixed
//! disks"): the collision is Walton's wall rule ([`crate::rules::wall`],
//! `m_ij = m_i`, `a_j w_j = 0`) with the normal `n = (r_i - r_k) / |r_i -
//! r_k|` from the wall disk's centre to the disk's, and the material of the
//! wall the disk lines (after [`Engine::set_materials`]); the TC model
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
//! disks whose wrapped centre lies in it, built once at [`Engine::new`] and
//! again when a wall is removed (its wall disks go with it). The full
//! neighbour scan and the crossing's partial scan read the lists of the
//! cells they visit; a scene without wall disks skips them on one
//! predictable branch.

use super::*;

/// The engine's wall disks and their per-cell lists.
#[derive(Debug, Clone, Default)]
pub(super) struct WallDisks {
    /// Every wall disk of the scene, centres wrapped into the periodic
    /// cell; never changed after [`Engine::new`].
    pub disks: Vec<scene::WallDisk>,
    /// `items[start[c]..start[c + 1]]` are the wall disks of cell `c` (only
    /// those of active walls).
    pub start: Vec<u32>,
    /// Wall-disk indices, by cell.
    pub items: Vec<u32>,
}

impl WallDisks {
    /// Takes the scene's wall disks (wrapped) and builds the lists.
    pub fn new(disks: &[scene::WallDisk], grid: &Grid, walls: &[WallState]) -> Self {
        let wrapped = disks
            .iter()
            .map(|d| scene::WallDisk {
                pos: grid.wrap(d.pos),
                ..*d
            })
            .collect();
        Self::from_wrapped(wrapped, grid, walls)
    }

    /// Takes wall disks already wrapped (a checkpoint's) as they are.
    pub fn from_wrapped(disks: Vec<scene::WallDisk>, grid: &Grid, walls: &[WallState]) -> Self {
        let mut w = WallDisks {
            disks,
            start: Vec::new(),
            items: Vec::new(),
        };
        w.rebuild(grid, walls);
        w
    }

    /// Rebuilds the lists from the disks of the active walls (counting
    /// sort by cell, wall-disk order kept inside a cell: deterministic).
    pub fn rebuild(&mut self, grid: &Grid, walls: &[WallState]) {
        let cells: Vec<Option<usize>> = self
            .disks
            .iter()
            .map(|d| {
                walls
                    .get(d.wall)
                    .is_some_and(|w| w.active)
                    .then(|| grid.index(grid.coords_of(d.pos)))
            })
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

impl Engine {
    /// The wall disks as the engine holds them: centres wrapped into the
    /// periodic cell, never moved. Those of a removed wall no longer take
    /// part in collisions (see [`Engine::remove_wall`]).
    pub fn wall_disks(&self) -> &[scene::WallDisk] {
        &self.wall_disks.disks
    }

    /// Wall-disk candidates of `i` (at `r`, `v` now, radius `a`) in cell
    /// `cell`, whose members appear shifted by `shift`.
    #[inline]
    pub(super) fn scan_wall_disks<const G: bool>(
        &self,
        r: Vec2,
        v: Vec2,
        a: f64,
        cell: usize,
        shift: Vec2,
        best: &mut Best,
    ) {
        for &k in self.wall_disks.in_cell(cell) {
            let wd = &self.wall_disks.disks[k as usize];
            let d = r - (wd.pos + shift);
            let s = a + wd.radius();
            let horizon = best.pend.time - self.now;
            let dt = if G {
                predict::fixed_disk_time_within(d, v, self.g, s, horizon)
            } else {
                predict::pair_time_within(d, v, s, horizon)
            };
            if let Some(dt) = dt {
                best.consider(self.now + dt, Pend::WallDisk(k));
            }
        }
    }

    /// Collision of disk `i` with wall disk `k`: Walton's wall rule along
    /// the line of centres, the wall's material, the TC model.
    pub(super) fn collide_wall_disk(
        &mut self,
        i: usize,
        k: usize,
        obs: &mut impl Observer,
    ) -> Result<(), EdError> {
        self.advance(i);
        let wd = self.wall_disks.disks[k];
        let w = wd.wall;
        let dr = self.min_image(self.kin[i].pos - wd.pos);
        let normal = dr / dr.length();
        debug_assert!(
            {
                let s = self.kin[i].radius + wd.radius();
                s - dr.length() <= 1e-8 * s
            },
            "disk {i} overlaps wall disk {k} by more than 1e-8 of contact at a collision at t = {}",
            self.now
        );
        self.stats.wall_disk_collisions += 1;
        self.collide_immobile(i, w, normal, obs)
    }

    /// Adds every disk overlapping a wall disk of an active wall to `out`
    /// (`pos`, `coords`: the fresh binning of [`Engine::check`]).
    pub(super) fn check_wall_disks(
        &self,
        pos: &[Vec2],
        coords: &[[usize; 2]],
        out: &mut Vec<Overlap>,
    ) {
        if !self.wall_disks.any() {
            return;
        }
        for i in (0..self.props.len()).filter(|&i| self.active[i]) {
            for dy in -1..=1 {
                let Some((cy, sy)) = self.grid.offset(1, coords[i][1], dy) else {
                    continue;
                };
                for dx in -1..=1 {
                    let Some((cx, sx)) = self.grid.offset(0, coords[i][0], dx) else {
                        continue;
                    };
                    let shift = Vec2::new(sx, sy);
                    for &k in self.wall_disks.in_cell(self.grid.index([cx, cy])) {
                        let wd = &self.wall_disks.disks[k as usize];
                        let s = self.kin[i].radius + wd.radius();
                        let depth = s - (pos[i] - wd.pos - shift).length();
                        if depth > 0.0 {
                            out.push(Overlap {
                                i,
                                partner: Partner::Wall(wd.wall),
                                depth,
                                contact: s,
                            });
                        }
                    }
                }
            }
        }
    }
}
