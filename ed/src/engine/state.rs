//! The engine's state records: the [`Engine`] itself and the per-particle
//! records it holds (docs/ed.md "Free flight and the delayed update" and "Events and
//! the queue"; docs/model.md section 2), with the counters the API shows.
//!
//! A disk's state is split by how often it is read: [`Kin`] (position,
//! velocity, own time, radius, collision counter, cell: one cache line,
//! read by every neighbour scan), [`Sched`] (its pending event and next
//! crossing, packed to 40 bytes) and [`Props`] (what only collisions need).
//! The record sizes are part of the memory budget (docs/performance.md)
//! and asserted here.

use scene::{Material, Partner, Vec2};

use super::list_store::NbLists;
use super::slots::CellSlots;
use super::wall_disks::WallDisks;
use crate::cells::Grid;
use crate::queue::Queue;
use crate::EdParams;

/// The hot part of a particle's state (one cache line).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Kin {
    /// Position at time `t`, in the frame of its cell (wrapped), m.
    pub(super) pos: Vec2,
    /// Velocity at time `t`, m/s.
    pub(super) vel: Vec2,
    /// The particle's own time, s.
    pub(super) t: f64,
    /// Radius, m.
    pub(super) radius: f64,
    /// Collision counter for invalidation: bumped whenever the trajectory
    /// changes (collision, exit).
    pub(super) version: u32,
    /// Linear index of its cell.
    pub(super) cell: u32,
    /// Its index in the scene (the engine numbers disks in spatial order,
    /// see [`EdParams::renumber`]; every id the API shows is this one).
    pub(super) id: u32,
}

impl Kin {
    /// The ghost record, index `N` (after every disk's): the value of the
    /// cells' unused slots, with a NaN position so that a scan's pair test
    /// never takes it, and no cell or scene index.
    pub(super) const GHOST: Kin = Kin {
        pos: Vec2::NAN,
        vel: Vec2::ZERO,
        t: 0.0,
        radius: 0.0,
        version: 0,
        cell: u32::MAX,
        id: u32::MAX,
    };
}

/// A particle's best trajectory event, as the loop reads it
/// (`WallDisk(k)`: an index into the engine's wall disks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Pend {
    None,
    Pair { j: u32, version: u32 },
    Wall(u32),
    Outflow,
    WallDisk(u32),
}

/// The kind of a [`Pending`] event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub(super) enum PendKind {
    None,
    Pair,
    Wall,
    Outflow,
    WallDisk,
}

/// A particle's best trajectory event, stored as plain fields so the
/// neighbour scan can update it with selects instead of branches: `a` is
/// the partner (pair) or the wall, `b` the partner's collision counter.
#[derive(Debug, Clone, Copy)]
#[repr(C, packed(4))]
pub(super) struct Pending {
    pub(super) time: f64,
    pub(super) kind: PendKind,
    pub(super) a: u32,
    pub(super) b: u32,
}

impl Pending {
    pub(super) const NONE: Pending = Pending {
        time: f64::INFINITY,
        kind: PendKind::None,
        a: 0,
        b: 0,
    };

    pub(super) fn new(time: f64, what: Pend) -> Self {
        let (kind, a, b) = match what {
            Pend::None => (PendKind::None, 0, 0),
            Pend::Pair { j, version } => (PendKind::Pair, j, version),
            Pend::Wall(w) => (PendKind::Wall, w, 0),
            Pend::Outflow => (PendKind::Outflow, 0, 0),
            Pend::WallDisk(k) => (PendKind::WallDisk, k, 0),
        };
        Self { time, kind, a, b }
    }

    pub(super) fn what(&self) -> Pend {
        match self.kind {
            PendKind::None => Pend::None,
            PendKind::Pair => Pend::Pair {
                j: self.a,
                version: self.b,
            },
            PendKind::Wall => Pend::Wall(self.a),
            PendKind::Outflow => Pend::Outflow,
            PendKind::WallDisk => Pend::WallDisk(self.a),
        }
    }
}

#[derive(Debug, Clone, Copy)]
#[repr(C, packed(4))]
pub(super) struct Crossing {
    pub(super) time: f64,
    pub(super) axis: u8,
    pub(super) forward: bool,
}

impl Crossing {
    pub(super) const NONE: Crossing = Crossing {
        time: f64::INFINITY,
        axis: 0,
        forward: false,
    };
}

/// A particle's scheduling state, kept together (40 bytes: its parts are
/// packed to 4-byte alignment): its best trajectory event, its next
/// crossing and its cell.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sched {
    pub(super) pend: Pending,
    pub(super) cross: Crossing,
    pub(super) coords: [u32; 2],
}

// The record sizes the memory budget counts on (docs/performance.md).
const _: () = assert!(std::mem::size_of::<Kin>() == 64 && std::mem::size_of::<Sched>() == 40);

/// What only collisions need: kept apart from the hot free-flight data,
/// together so a collision touches one line per disk.
#[derive(Debug, Clone, Copy)]
pub(super) struct Props {
    /// Mass, kg.
    pub(super) mass: f64,
    /// Spin, rad/s.
    pub(super) spin: f64,
    /// Time of the last collision, s (`-inf` before the first).
    pub(super) last: f64,
    /// Collisions so far (pair and wall).
    pub(super) collisions: u64,
}

#[derive(Debug, Clone)]
pub(super) struct WallState {
    pub(super) normal: Vec2,
    /// `n . p0`: the wall line is `n . r = offset`.
    pub(super) offset: f64,
    pub(super) material: Material,
    pub(super) active: bool,
}

/// Collapse-guard bookkeeping.
#[derive(Debug, Clone, Copy)]
pub(super) struct GuardState {
    pub(super) start: f64,
    pub(super) events: u64,
    pub(super) window: u64,
}

/// Counters of what the engine has done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Events processed: collisions, cell crossings, shell exits and exits
    /// (stale events not included).
    pub events: u64,
    /// Disk-disk collisions.
    pub pair_collisions: u64,
    /// Disk-wall collisions (flat walls and wall disks).
    pub wall_collisions: u64,
    /// Of the wall collisions, those with a wall disk.
    pub wall_disk_collisions: u64,
    /// Cell crossings.
    pub cell_crossings: u64,
    /// Shell exits (neighbour-list rebuilds, [`crate::Neighbours::List`]).
    pub shell_exits: u64,
    /// Events found stale (a partner's trajectory had changed) and dropped.
    pub stale_events: u64,
    /// Disks that left through the outflow level.
    pub exits: u64,
}

impl Stats {
    /// Pair plus wall collisions.
    pub fn collisions(&self) -> u64 {
        self.pair_collisions + self.wall_collisions
    }
}

/// An overlap found by [`Engine::check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlap {
    /// The disk (for pairs, the lower index).
    pub i: usize,
    /// The other disk or the wall (a wall disk is reported as the wall it
    /// lines, with `contact` the sum of the two radii).
    pub partner: Partner,
    /// Interpenetration depth, m (`> 0`).
    pub depth: f64,
    /// Contact distance: sum of radii (disk or wall disk), or the radius
    /// for a flat wall, m.
    pub contact: f64,
}

impl Overlap {
    /// Depth relative to the contact distance.
    pub fn relative(&self) -> f64 {
        self.depth / self.contact
    }
}

/// The event-driven engine for hard, inelastic, rough disks.
#[derive(Debug, Clone)]
pub struct Engine {
    pub(super) params: EdParams,
    pub(super) g: Vec2,
    pub(super) half_g: Vec2,
    /// `g != 0`: predictions take the parabolic path (else a linear one,
    /// monomorphised, same results).
    pub(super) has_gravity: bool,
    pub(super) walls: Vec<WallState>,
    /// The immobile disks of rough walls, with their per-cell lists.
    pub(super) wall_disks: WallDisks,
    pub(super) disk_material: Material,
    pub(super) outflow_y: Option<f64>,
    pub(super) grid: Grid,
    /// The members of each cell.
    pub(super) cells: CellSlots,
    /// The gather buffer of the scans (9 cells' slots).
    pub(super) scratch: Vec<u32>,
    /// Index of the ghost record, `N`: one extra `Kin` with a NaN position,
    /// the value of the cells' unused slots (a valid record to read).
    pub(super) ghost: u32,
    pub(super) kin: Vec<Kin>,
    /// Neighbour lists ([`crate::Neighbours::List`]); then `grid`, `cells`,
    /// `Kin::cell` and `Sched::coords` form the grid of shell centres
    /// instead of positions.
    pub(super) lists: bool,
    pub(super) nb: NbLists,
    /// Largest radius, m.
    pub(super) a_max: f64,
    /// The engine's index of each scene disk (the inverse of `Kin::id`).
    pub(super) slot_of: Vec<u32>,
    pub(super) props: Vec<Props>,
    pub(super) active: Vec<bool>,
    pub(super) sched: Vec<Sched>,
    pub(super) queue: Queue,
    pub(super) now: f64,
    pub(super) stats: Stats,
    pub(super) n_active: usize,
    pub(super) guard: GuardState,
}
