//! What the engine shows between events: time, parameters, the resolved
//! neighbour search, snapshots, counters, and the translation between
//! scene indices (the API's) and the engine's own numbering (docs/ed.md
//! "Numbering").

use scene::Snapshot;

use super::state::{Engine, Stats};
use crate::{EdParams, Neighbours};

impl Engine {
    /// Current simulated time, s.
    pub fn time(&self) -> f64 {
        self.now
    }

    /// The neighbour search in use ([`Neighbours::Auto`] resolved).
    pub fn neighbours(&self) -> Neighbours {
        if self.lists {
            Neighbours::List {
                shell: self.nb.delta / (2.0 * self.a_max),
            }
        } else {
            Neighbours::CellList
        }
    }

    /// The parameters the engine runs with.
    pub fn params(&self) -> &EdParams {
        &self.params
    }

    /// The state of every active disk at [`Engine::time`], positions wrapped
    /// into the periodic cell. Does not change the engine.
    pub fn snapshot(&self) -> Snapshot {
        let mut s = Snapshot {
            time: self.now,
            ..Snapshot::default()
        };
        for id in 0..self.slot_of.len() {
            let i = self.slot_of[id] as usize;
            if !self.active[i] {
                continue;
            }
            let (p, v) = self.state_at(i);
            s.id.push(id);
            s.pos.push(self.grid.wrap(p));
            s.vel.push(v);
            s.spin.push(self.props[i].spin);
            s.radius.push(self.kin[i].radius);
            s.mass.push(self.props[i].mass);
        }
        s
    }

    /// Collisions (pair and wall) disk `id` has had; 0 for an unknown id.
    pub fn collision_count(&self, id: usize) -> u64 {
        self.slot(id).map_or(0, |i| self.props[i].collisions)
    }

    /// Time of disk `id`'s last collision, s; `None` if it has had none (or
    /// the id is unknown).
    pub fn last_collision_time(&self, id: usize) -> Option<f64> {
        self.slot(id)
            .map(|i| self.props[i].last)
            .filter(|t| t.is_finite())
    }

    /// Whether disk `id` is still in the simulation (not exited).
    pub fn is_active(&self, id: usize) -> bool {
        self.slot(id).is_some_and(|i| self.active[i])
    }

    /// The engine's index of scene disk `id`, if there is one.
    pub(super) fn slot(&self, id: usize) -> Option<usize> {
        self.slot_of.get(id).map(|&i| i as usize)
    }

    /// The scene index of the engine's disk `i`.
    #[inline]
    pub(super) fn id(&self, i: usize) -> usize {
        self.kin[i].id as usize
    }

    /// What the engine has done so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Disks still in the simulation.
    pub fn n_active(&self) -> usize {
        self.n_active
    }

    /// The wall disks as the engine holds them: centres wrapped into the
    /// periodic cell, never moved. Those of a removed wall no longer take
    /// part in collisions (see [`Engine::remove_wall`]).
    pub fn wall_disks(&self) -> &[scene::WallDisk] {
        &self.wall_disks.disks
    }
}
