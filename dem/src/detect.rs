//! Contact detection through rapier2d: its BVH broad phase and parry2d's
//! narrow phase, run as a [`CollisionPipeline`] on colliders that have no
//! rigid bodies (we integrate the motion ourselves, docs/model.md section 7).
//!
//! The detection runs with a prediction distance `skin` and returns every
//! pair whose surfaces are closer than it: a Verlet list. The engine repeats
//! it only when some disk has moved more than `skin / 2` since the last run,
//! so any pair that can touch before the next run is in the list (two disks
//! each moving less than `skin / 2` close a gap by less than `skin`); the
//! overlaps themselves are recomputed exactly every step from the positions.
//!
//! Units: rapier tunes its tolerances for bodies of about a metre (its BVH
//! fattens every leaf by 4% of its length unit, which the collision pipeline
//! fixes at 1 m). Millimetre disks would then all overlap each other's fat
//! boxes and every detection would cost O(N^2). The rapier world is therefore
//! scaled so that the largest diameter is 1; only the list of pairs comes
//! back, so the scale never reaches the forces.
//!
//! Wall disks (the immobile disks of rough walls) are colliders of their
//! own kind, without rigid bodies, like everything here: rapier treats a
//! collider without a parent as fixed. They pair with disks and ghosts only.
//!
//! Periodic directions: rapier knows no periodicity, so a disk within
//! `2 a_max + skin` of a periodic boundary gets a ghost collider one period
//! away (and a corner ghost when it is near two boundaries). Ghosts collide
//! with real disks only; a reported disk-ghost pair is the pair of the two
//! disks, whose geometry the engine takes from the minimum image.

use rapier2d_f64::prelude::{
    ActiveCollisionTypes, BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet,
    CollisionPipeline, Group, InteractionGroups, InteractionTestMode, IslandManager, NarrowPhase,
    RigidBodySet, SharedShape,
};
use scene::{Pose, Vec2};

const KIND_DISK: u128 = 0;
const KIND_GHOST: u128 = 1;
const KIND_WALL: u128 = 2;
const KIND_WALL_DISK: u128 = 3;

fn tag(kind: u128, index: usize) -> u128 {
    (kind << 64) | index as u128
}

fn untag(data: u128) -> (u128, usize) {
    (data >> 64, (data & u128::from(u64::MAX)) as usize)
}

const G_DISK: Group = Group::GROUP_1;
const G_GHOST: Group = Group::GROUP_2;
const G_WALL: Group = Group::GROUP_3;
const G_WALL_DISK: Group = Group::GROUP_4;

/// The other party of a candidate pair, as the engine sees it: a wall disk
/// is its own kind here (its geometry is a disk's), and is reported as its
/// wall only in the records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Other {
    /// Another disk, by scene index (always larger than the first disk's).
    Disk(usize),
    /// A flat wall, by scene index.
    Wall(usize),
    /// A wall disk, by index in the scene's `wall_disks`.
    WallDisk(usize),
}

/// What the detector is built from: the disks and the walls in the
/// engine's own terms, so that an engine resumed from a checkpoint builds it
/// exactly as a new one does.
pub(crate) struct Layout<'a> {
    /// Disk centres, m.
    pub(crate) pos: &'a [Vec2],
    /// Disk radii, m.
    pub(crate) radius: &'a [f64],
    /// Walls as (point on the line, unit normal into the domain).
    pub(crate) walls: &'a [(Vec2, Vec2)],
    /// Wall disks as (centre, radius), m.
    pub(crate) wall_disks: &'a [(Vec2, f64)],
    /// The domain's lower-left corner and size, m.
    pub(crate) min: Vec2,
    /// The domain's size, m.
    pub(crate) size: Vec2,
    /// Periodic directions (x, y).
    pub(crate) periodic: [bool; 2],
}

/// The rapier collision world mirroring the disks and walls.
pub(crate) struct Detector {
    pipeline: CollisionPipeline,
    islands: IslandManager,
    broad: BroadPhaseBvh,
    narrow: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    disks: Vec<Option<ColliderHandle>>,
    radii: Vec<f64>,
    walls: Vec<Option<ColliderHandle>>,
    wall_disks: Vec<Option<ColliderHandle>>,
    /// Ghost slots per disk: index `3 * (sx + 1) + (sy + 1)` for shifts
    /// `sx, sy` in `{-1, 0, 1}` (the `(0, 0)` slot is unused).
    ghosts: Vec<[Option<ColliderHandle>; 9]>,
    ghost_enabled: Vec<u16>,
    skin: f64,
    periodic: [bool; 2],
    min: Vec2,
    size: Vec2,
    cutoff: f64,
    /// Length scale: rapier coordinates are `scale` times ours.
    scale: f64,
    /// Number of detections run.
    pub runs: u64,
    /// Pairs the broad phase handed to the narrow phase at the last run.
    pub broad_pairs: u64,
}

/// The disks' colliders, scaled by `scale`.
fn insert_disks(
    colliders: &mut ColliderSet,
    layout: &Layout,
    scale: f64,
) -> Vec<Option<ColliderHandle>> {
    let disk_groups = InteractionGroups::new(
        G_DISK,
        G_DISK | G_GHOST | G_WALL | G_WALL_DISK,
        InteractionTestMode::And,
    );
    layout
        .pos
        .iter()
        .zip(layout.radius)
        .enumerate()
        .map(|(k, (&p, &r))| {
            Some(
                colliders.insert(
                    ColliderBuilder::ball(r * scale)
                        .translation(p * scale)
                        .active_collision_types(ActiveCollisionTypes::all())
                        .collision_groups(disk_groups)
                        .user_data(tag(KIND_DISK, k))
                        .build(),
                ),
            )
        })
        .collect()
}

/// The walls' colliders, scaled by `scale`.
fn insert_walls(
    colliders: &mut ColliderSet,
    layout: &Layout,
    scale: f64,
) -> Vec<Option<ColliderHandle>> {
    let wall_groups = InteractionGroups::new(G_WALL, G_DISK, InteractionTestMode::And);
    // parry's half-space has an infinite AABB, which makes rapier's BVH
    // pair every node with every other (a detection then costs O(N^2)). The
    // detection only needs the wall's inside near the disks, so it gets a
    // slab: a box whose face is the wall line, `reach` long either side of
    // the domain's centre and `reach` thick. The forces use the exact line.
    let size = layout.size;
    let reach = 100.0 * (size.x + size.y);
    let centre = layout.min + size * 0.5;
    layout
        .walls
        .iter()
        .enumerate()
        .map(|(k, &(point, n))| {
            // The foot of the domain's centre on the wall line.
            let foot = centre - n * n.dot(centre - point);
            let angle = (-n.x).atan2(n.y);
            let pose = Pose::new((foot - n * (0.5 * reach)) * scale, angle);
            Some(
                colliders.insert(
                    ColliderBuilder::new(SharedShape::cuboid(reach * scale, 0.5 * reach * scale))
                        .position(pose)
                        .active_collision_types(ActiveCollisionTypes::all())
                        .collision_groups(wall_groups)
                        .user_data(tag(KIND_WALL, k))
                        .build(),
                ),
            )
        })
        .collect()
}

/// The wall disks' colliders, scaled by `scale`.
fn insert_wall_disks(
    colliders: &mut ColliderSet,
    layout: &Layout,
    scale: f64,
) -> Vec<Option<ColliderHandle>> {
    // Wall disks sit at their place in the periodic cell, so that the
    // ghosts of the disks near the opposite boundary meet them.
    let wrap = |mut p: Vec2| {
        for axis in 0..2 {
            if layout.periodic[axis] {
                p[axis] =
                    layout.min[axis] + (p[axis] - layout.min[axis]).rem_euclid(layout.size[axis]);
            }
        }
        p
    };
    let wall_disk_groups =
        InteractionGroups::new(G_WALL_DISK, G_DISK | G_GHOST, InteractionTestMode::And);
    layout
        .wall_disks
        .iter()
        .enumerate()
        .map(|(k, &(p, r))| {
            Some(
                colliders.insert(
                    ColliderBuilder::ball(r * scale)
                        .translation(wrap(p) * scale)
                        .active_collision_types(ActiveCollisionTypes::all())
                        .collision_groups(wall_disk_groups)
                        .user_data(tag(KIND_WALL_DISK, k))
                        .build(),
                ),
            )
        })
        .collect()
}

impl Detector {
    /// Colliders for every disk and wall of `layout`; `skin` is the
    /// prediction distance, m.
    pub(crate) fn new(layout: &Layout, skin: f64) -> Self {
        let a_max = layout.radius.iter().copied().fold(0.0, f64::max);
        let scale = if a_max > 0.0 { 0.5 / a_max } else { 1.0 };
        let mut colliders = ColliderSet::with_capacity(layout.pos.len() + layout.walls.len());
        let disks = insert_disks(&mut colliders, layout, scale);
        let walls = insert_walls(&mut colliders, layout, scale);
        let wall_disks = insert_wall_disks(&mut colliders, layout, scale);
        let aw_max = layout.wall_disks.iter().map(|w| w.1).fold(0.0, f64::max);
        let n = layout.pos.len();
        Self {
            pipeline: CollisionPipeline::new(),
            islands: IslandManager::new(),
            broad: BroadPhaseBvh::new(),
            narrow: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders,
            disks,
            radii: layout.radius.iter().map(|r| r * scale).collect(),
            walls,
            wall_disks,
            ghosts: vec![[None; 9]; n],
            ghost_enabled: vec![0; n],
            skin,
            periodic: layout.periodic,
            min: layout.min,
            size: layout.size,
            // A ghost is needed while the disk can come within the skin of a
            // disk or a wall disk across the boundary.
            cutoff: a_max + a_max.max(aw_max) + skin,
            scale,
            runs: 0,
            broad_pairs: 0,
        }
    }

    /// Removes a disk's collider and ghosts (it left the simulation).
    pub(crate) fn remove_disk(&mut self, k: usize) {
        if let Some(h) = self.disks[k].take() {
            self.colliders
                .remove(h, &mut self.islands, &mut self.bodies, false);
        }
        for slot in self.ghosts[k].iter_mut() {
            if let Some(h) = slot.take() {
                self.colliders
                    .remove(h, &mut self.islands, &mut self.bodies, false);
            }
        }
        self.ghost_enabled[k] = 0;
    }

    /// Removes a wall's collider.
    pub(crate) fn remove_wall(&mut self, w: usize) {
        if let Some(h) = self.walls[w].take() {
            self.colliders
                .remove(h, &mut self.islands, &mut self.bodies, false);
        }
    }

    /// Removes a wall disk's collider (its wall was removed).
    pub(crate) fn remove_wall_disk(&mut self, k: usize) {
        if let Some(h) = self.wall_disks[k].take() {
            self.colliders
                .remove(h, &mut self.islands, &mut self.bodies, false);
        }
    }

    /// Shifts (in periods) of the ghosts disk position `p` needs, as a bit
    /// set over the slots.
    fn ghost_slots(&self, p: Vec2) -> u16 {
        let mut shifts = [[false; 3]; 2];
        for axis in 0..2 {
            shifts[axis][1] = true;
            if self.periodic[axis] {
                let rel = p[axis] - self.min[axis];
                // Near the lower boundary: an image one period up (+1).
                shifts[axis][2] = rel < self.cutoff;
                // Near the upper boundary: an image one period down (-1).
                shifts[axis][0] = rel >= self.size[axis] - self.cutoff;
            }
        }
        let mut bits = 0u16;
        for (ix, &ox) in shifts[0].iter().enumerate() {
            for (iy, &oy) in shifts[1].iter().enumerate() {
                if ox && oy && !(ix == 1 && iy == 1) {
                    bits |= 1 << (3 * ix + iy);
                }
            }
        }
        bits
    }

    /// Moves every collider to `pos` (wrapped into the periodic cell) and
    /// runs rapier's broad and narrow phase. Fills `out` with every pair
    /// closer than the skin, sorted and without duplicates.
    pub(crate) fn detect(&mut self, pos: &[Vec2], out: &mut Vec<(u32, Other)>) {
        self.runs += 1;
        let ghost_groups =
            InteractionGroups::new(G_GHOST, G_DISK | G_WALL_DISK, InteractionTestMode::And);
        for (k, &p) in pos.iter().enumerate() {
            let Some(h) = self.disks[k] else { continue };
            if let Some(c) = self.colliders.get_mut(h) {
                c.set_translation(p * self.scale);
            }
            if !(self.periodic[0] || self.periodic[1]) {
                continue;
            }
            let need = self.ghost_slots(p);
            if need == 0 && self.ghost_enabled[k] == 0 {
                continue;
            }
            for slot in 0..9 {
                let wanted = need & (1 << slot) != 0;
                let (sx, sy) = ((slot / 3) as f64 - 1.0, (slot % 3) as f64 - 1.0);
                let at = (p + Vec2::new(sx * self.size.x, sy * self.size.y)) * self.scale;
                match (self.ghosts[k][slot], wanted) {
                    (Some(g), _) => {
                        let c = &mut self.colliders[g];
                        if wanted {
                            c.set_translation(at);
                        }
                        if c.is_enabled() != wanted {
                            c.set_enabled(wanted);
                        }
                    }
                    (None, true) => {
                        self.ghosts[k][slot] = Some(
                            self.colliders.insert(
                                ColliderBuilder::ball(self.radii[k])
                                    .translation(at)
                                    .active_collision_types(ActiveCollisionTypes::all())
                                    .collision_groups(ghost_groups)
                                    .user_data(tag(KIND_GHOST, k))
                                    .build(),
                            ),
                        );
                    }
                    (None, false) => {}
                }
            }
            self.ghost_enabled[k] = need;
        }

        self.pipeline.step(
            self.skin * self.scale,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &(),
            &(),
        );

        out.clear();
        self.broad_pairs = 0;
        for pair in self.narrow.contact_pairs() {
            self.broad_pairs += 1;
            if !pair.manifolds.iter().any(|m| !m.points.is_empty()) {
                continue;
            }
            let (Some(c1), Some(c2)) = (
                self.colliders.get(pair.collider1),
                self.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let (k1, i1) = untag(c1.user_data);
            let (k2, i2) = untag(c2.user_data);
            let entry = match (k1, k2) {
                (KIND_WALL, KIND_DISK) => (i2 as u32, Other::Wall(i1)),
                (KIND_DISK, KIND_WALL) => (i1 as u32, Other::Wall(i2)),
                (KIND_WALL_DISK, KIND_DISK | KIND_GHOST) => (i2 as u32, Other::WallDisk(i1)),
                (KIND_DISK | KIND_GHOST, KIND_WALL_DISK) => (i1 as u32, Other::WallDisk(i2)),
                (KIND_DISK | KIND_GHOST, KIND_DISK | KIND_GHOST) if i1 != i2 => {
                    (i1.min(i2) as u32, Other::Disk(i1.max(i2)))
                }
                _ => continue,
            };
            out.push(entry);
        }
        out.sort_unstable_by_key(|&(i, p)| key(i, p));
        out.dedup();
    }
}

/// A total order on pairs: by disk, then disks before walls before wall
/// disks, then index.
pub(crate) fn key(i: u32, p: Other) -> (u32, u8, usize) {
    match p {
        Other::Disk(j) => (i, 0, j),
        Other::Wall(w) => (i, 1, w),
        Other::WallDisk(k) => (i, 2, k),
    }
}
