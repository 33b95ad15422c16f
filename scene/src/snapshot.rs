//! Engine-independent views of a simulation: snapshots of particle state and
//! records of collisions. Both engines produce them, so observables written
//! against them serve either.

use crate::Vec2;

/// The state of every disk still in the simulation at one time.
///
/// Vectors are parallel: entry `k` of each describes disk `id[k]` (its index
/// in the scene). Disks that left through the outflow are absent.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Simulated time, s.
    pub time: f64,
    /// Scene index of each disk.
    pub id: Vec<usize>,
    /// Positions, m.
    pub pos: Vec<Vec2>,
    /// Velocities, m/s.
    pub vel: Vec<Vec2>,
    /// Spins (counter-clockwise positive), rad/s.
    pub spin: Vec<f64>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses, kg.
    pub mass: Vec<f64>,
}

impl Snapshot {
    /// Number of disks in the snapshot.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True if no disk is left.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}

/// The other party of a collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// Another disk, by scene index.
    Disk(usize),
    /// A wall, by scene index.
    Wall(usize),
}

/// One collision (ED) or one completed contact (DEM), as offered to observers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionRecord {
    /// Simulated time of the collision, s.
    pub time: f64,
    /// Scene index of the first disk.
    pub i: usize,
    /// The other party.
    pub partner: Partner,
    /// Unit normal from the partner towards disk `i` at contact.
    pub normal: Vec2,
    /// Impulse (momentum change) received by disk `i`, kg m/s; the partner
    /// received its opposite.
    pub impulse: Vec2,
    /// Centre of disk `i` at the collision, m (event-driven engine). `None`
    /// for a DEM contact, which spans many positions: its stress comes from
    /// its contact forces step by step, not from this record.
    pub pos: Option<Vec2>,
    /// Kinetic energy dissipated by the collision, J. Never negative,
    /// except for the event-driven engine's TC lift on an immobile
    /// partner under gravity (docs/ed.md), which may add at most
    /// `m (|g_n| t_c)^2 / 2` and reports it here as a negative loss.
    pub energy_lost: f64,
}
