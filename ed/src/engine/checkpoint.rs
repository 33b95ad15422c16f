//! Exact engine checkpoints: everything the engine needs to continue
//! bit-identically, without the event queue.
//!
//! An event-driven engine is a deterministic function of its state, and the
//! queue is not part of that state: it only orders the per-particle slots,
//! and its order is total (time, then slot; `queue/mod.rs`). So a
//! [`Checkpoint`] stores each particle's own time, position, velocity, spin,
//! collision counter, collision count, last-collision time (the TC model,
//! docs/model.md section 4), its pending trajectory event and its next cell
//! crossing, the wall disks, every cell's members in their exact order
//! (the order in which a neighbour scan meets candidates decides ties),
//! the walls with their
//! current state (a removed bottom, changed materials), the stats, the
//! collapse guard's window and the parameters; with neighbour lists
//! ([`crate::Neighbours::List`]) also every list in its exact order and
//! every shell centre (the shell-centre grid is held in the cells).
//! [`Engine::from_checkpoint`]
//! rebuilds the queue by setting every slot to the earlier of its pending
//! event and its crossing, exactly what the engine had set; any queue
//! implementation then pops the same slots in the same order, so a resumed
//! run is bit-identical to an uninterrupted one (`tests/checkpoint.rs`).
//!
//! The byte format ([`Checkpoint::to_bytes`]) is the crate's own, little
//! endian, every `f64` as its raw bits (no decimal round trip):
//!
//! ```text
//! magic "EDCKPT\r\n" (8 bytes) | version u32 | body length u64 |
//! FNV-1a 64 checksum of the body u64 | body
//! ```
//!
//! A truncated, foreign, corrupted or inconsistent file is an
//! [`EdError::Checkpoint`] naming what was wrong, never a panic: lengths
//! are checked against the bytes left before anything is allocated, and
//! [`Engine::from_checkpoint`] checks every index and every cell's members
//! before it trusts them.

use scene::{Material, Vec2};
use serde::{Deserialize, Serialize};

mod format;

use super::build::{Clock, Frame, Records};
use super::list_store::{NbLists, NB_BITS, NB_MASK};
use super::slots::CellSlots;
use super::state::{
    Crossing, Engine, GuardState, Kin, PendKind, Pending, Props, Sched, Stats, WallState,
};
use super::wall_disks::WallDisks;
use crate::cells::{Grid, GridParts, NONE};
use crate::mem::huge_with_capacity;
use crate::queue::EventQueue;
use crate::{EdError, EdParams, QueueKind};

/// The full state of an [`Engine`], queue-independent, serde-serialisable;
/// see the module docs for what it holds and [`Checkpoint::to_bytes`] for
/// the byte format. Its fields are private: build one with
/// [`Engine::checkpoint`] or [`Checkpoint::from_bytes`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    params: EdParams,
    now: f64,
    gravity: [f64; 2],
    outflow_y: Option<f64>,
    disk_material: Material,
    walls: Vec<WallRecord>,
    wall_disks: Vec<WallDiskRecord>,
    grid: GridParts,
    /// Every cell's members, in order.
    cells: Vec<Vec<u32>>,
    particles: Vec<ParticleRecord>,
    /// The neighbour lists, if the engine ran with them.
    lists: Option<ListsRecord>,
    stats: [u64; 8],
    n_active: u64,
    guard_start: f64,
    guard_events: u64,
    guard_window: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct WallRecord {
    normal: [f64; 2],
    offset: f64,
    material: Material,
    active: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct WallDiskRecord {
    pos: [f64; 2],
    radius: f64,
    wall: u64,
}

/// Neighbour lists: the shell half-width and criterion (raw bits), the
/// list layout, every list's words (length, then entries) and every shell
/// centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ListsRecord {
    delta: f64,
    reach: f64,
    lines: u64,
    cap: u64,
    words: Vec<u32>,
    centres: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct ParticleRecord {
    pos: [f64; 2],
    vel: [f64; 2],
    t: f64,
    radius: f64,
    version: u32,
    cell: u32,
    pend_time: f64,
    /// 0 none, 1 pair, 2 wall, 3 outflow, 4 wall disk.
    pend_kind: u8,
    pend_a: u32,
    pend_b: u32,
    cross_time: f64,
    cross_axis: u8,
    cross_forward: bool,
    coords: [u32; 2],
    mass: f64,
    spin: f64,
    last: f64,
    collisions: u64,
    active: bool,
    /// Its index in the scene (records are in the engine's order).
    id: u32,
}

impl ParticleRecord {
    /// The record of a disk's three records and its activity.
    fn of(k: &Kin, s: &Sched, p: &Props, active: bool) -> ParticleRecord {
        ParticleRecord {
            pos: k.pos.to_array(),
            vel: k.vel.to_array(),
            t: k.t,
            radius: k.radius,
            version: k.version,
            cell: k.cell,
            pend_time: s.pend.time,
            pend_kind: s.pend.kind as u8,
            pend_a: s.pend.a,
            pend_b: s.pend.b,
            cross_time: s.cross.time,
            cross_axis: s.cross.axis,
            cross_forward: s.cross.forward,
            coords: s.coords,
            mass: p.mass,
            spin: p.spin,
            last: p.last,
            collisions: p.collisions,
            active,
            id: k.id,
        }
    }
}

impl Checkpoint {
    /// Simulated time of the checkpoint, s.
    pub fn time(&self) -> f64 {
        self.now
    }

    /// The parameters the engine ran with.
    pub fn params(&self) -> &EdParams {
        &self.params
    }

    /// Number of disks (active or exited).
    pub fn n_disks(&self) -> usize {
        self.particles.len()
    }

    /// The same state, to be resumed on another queue implementation (the
    /// event sequence does not depend on it).
    pub fn with_queue(mut self, queue: QueueKind) -> Checkpoint {
        self.params.queue = queue;
        self
    }
}

impl Engine {
    /// The engine's full state (see [`Checkpoint`]); does not change the
    /// engine. Resume with [`Engine::from_checkpoint`].
    pub fn checkpoint(&self) -> Checkpoint {
        let n = self.props.len();
        let particles = (0..n)
            .map(|i| {
                ParticleRecord::of(&self.kin[i], &self.sched[i], &self.props[i], self.active[i])
            })
            .collect();
        let st = &self.stats;
        Checkpoint {
            params: self.params,
            now: self.now,
            gravity: self.g.to_array(),
            outflow_y: self.outflow_y,
            disk_material: self.disk_material,
            walls: self
                .walls
                .iter()
                .map(|w| WallRecord {
                    normal: w.normal.to_array(),
                    offset: w.offset,
                    material: w.material,
                    active: w.active,
                })
                .collect(),
            wall_disks: self
                .wall_disks
                .disks
                .iter()
                .map(|d| WallDiskRecord {
                    pos: d.pos.to_array(),
                    radius: d.radius(),
                    wall: d.wall as u64,
                })
                .collect(),
            grid: self.grid.to_parts(),
            cells: self.cells.to_lists(),
            particles,
            lists: self.lists.then(|| ListsRecord {
                delta: self.nb.delta,
                reach: self.nb.reach,
                lines: self.nb.lines as u64,
                cap: self.nb.cap as u64,
                words: self.nb.flat().to_vec(),
                centres: self.nb.centre.iter().map(|c| c.to_array()).collect(),
            }),
            stats: [
                st.events,
                st.pair_collisions,
                st.wall_collisions,
                st.wall_disk_collisions,
                st.cell_crossings,
                st.stale_events,
                st.exits,
                st.shell_exits,
            ],
            n_active: self.n_active as u64,
            guard_start: self.guard.start,
            guard_events: self.guard.events,
            guard_window: self.guard.window,
        }
    }

    /// Rebuilds the engine a [`Checkpoint`] was taken from, with a fresh
    /// queue of the checkpoint's [`QueueKind`]; running it gives the same
    /// bits as running the original. Checks the checkpoint's consistency
    /// first (parameter and material ranges, every index, every cell
    /// list), so a crafted or damaged checkpoint is an
    /// [`EdError::Checkpoint`] (or a parameter error), never a panic.
    pub fn from_checkpoint(cp: &Checkpoint) -> Result<Engine, EdError> {
        cp.params.validate()?;
        crate::error::check_material(|| "disk-disk material".into(), &cp.disk_material)?;
        for (k, w) in cp.walls.iter().enumerate() {
            crate::error::check_material(|| format!("wall {k}"), &w.material)?;
        }
        let grid = Grid::from_parts(&cp.grid).ok_or_else(|| {
            bad(format!(
                "the cell grid ({} x {} cells, {} and {} edges) is not a grid, expected n + 1 edges per axis and at least one cell",
                cp.grid.n[0],
                cp.grid.n[1],
                cp.grid.edges[0].len(),
                cp.grid.edges[1].len()
            ))
        })?;
        if cp.cells.len() != grid.len() {
            return Err(bad(format!(
                "{} cells' members, expected one list per cell ({})",
                cp.cells.len(),
                grid.len()
            )));
        }
        let n = cp.particles.len();
        if n >= NONE as usize {
            return Err(bad(format!("{n} particles, expected fewer than {NONE}")));
        }
        validate_particles(cp, &grid)?;
        let (walls, wall_disks) = walls_of(cp, &grid)?;
        let cells = CellSlots::from_lists(&cp.cells, 4, n as u32).ok_or_else(|| {
            bad(
                "a cell holds more disks than an engine's cell can take, expected no more than a running engine holds"
                    .to_string(),
            )
        })?;
        let records = records_of(cp);
        let nb = match &cp.lists {
            Some(l) => Some(lists_from(l, n, &grid)?),
            None => None,
        };
        let frame = Frame {
            params: cp.params,
            gravity: Vec2::from_array(cp.gravity),
            walls,
            wall_disks,
            disk_material: cp.disk_material,
            outflow_y: cp.outflow_y,
            grid,
            cells,
            nb,
            a_max: cp.particles.iter().map(|q| q.radius).fold(0.0, f64::max),
        };
        // The scene indices must be a permutation of 0..n.
        let mut e = Engine::assemble(frame, records, clock_of(cp)).map_err(|i| {
            bad(format!(
                "particle {i}: scene index {}, expected each index below {n} once",
                cp.particles[i].id
            ))
        })?;
        // Exactly what `schedule` (or `exit`) last set for each slot.
        for (i, q) in cp.particles.iter().enumerate() {
            let t = if q.active {
                q.pend_time.min(q.cross_time)
            } else {
                f64::INFINITY
            };
            e.queue.set(i, t);
        }
        Ok(e)
    }
}

/// The walls and wall disks of a checkpoint, the wall disks checked and
/// taken as stored (wrapped), bit for bit.
fn walls_of(cp: &Checkpoint, grid: &Grid) -> Result<(Vec<WallState>, WallDisks), EdError> {
    let mut disks = Vec::with_capacity(cp.wall_disks.len());
    for (k, d) in cp.wall_disks.iter().enumerate() {
        if !(d.radius > 0.0 && d.radius.is_finite()) || d.wall >= cp.walls.len() as u64 {
            return Err(bad(format!(
                "wall disk {k}: radius {} m on wall {}, expected a finite radius > 0 on one of the {} walls",
                d.radius,
                d.wall,
                cp.walls.len()
            )));
        }
        disks.push(scene::WallDisk::new(
            Vec2::from_array(d.pos),
            d.radius,
            d.wall as usize,
        ));
    }
    let walls: Vec<WallState> = cp
        .walls
        .iter()
        .map(|w| WallState {
            normal: Vec2::from_array(w.normal),
            offset: w.offset,
            material: w.material,
            active: w.active,
        })
        .collect();
    let wall_disks =
        WallDisks::from_wrapped(disks, grid, |w| walls.get(w).is_some_and(|x| x.active));
    Ok((walls, wall_disks))
}

/// Where the checkpointed run stood.
fn clock_of(cp: &Checkpoint) -> Clock {
    let [events, pair_collisions, wall_collisions, wall_disk_collisions, cell_crossings, stale_events, exits, shell_exits] =
        cp.stats;
    Clock {
        now: cp.now,
        stats: Stats {
            events,
            pair_collisions,
            wall_collisions,
            wall_disk_collisions,
            cell_crossings,
            stale_events,
            exits,
            shell_exits,
        },
        n_active: cp.n_active as usize,
        guard: GuardState {
            start: cp.guard_start,
            events: cp.guard_events,
            window: cp.guard_window,
        },
    }
}

/// The per-disk records of a checkpoint, as the engine held them.
fn records_of(cp: &Checkpoint) -> Records {
    let n = cp.particles.len();
    let mut r = Records {
        kin: huge_with_capacity(n + 1),
        props: huge_with_capacity(n),
        sched: huge_with_capacity(n),
        active: Vec::with_capacity(n),
    };
    for q in &cp.particles {
        r.kin.push(Kin {
            pos: Vec2::from_array(q.pos),
            vel: Vec2::from_array(q.vel),
            t: q.t,
            radius: q.radius,
            version: q.version,
            cell: q.cell,
            id: q.id,
        });
        let kind = match q.pend_kind {
            0 => PendKind::None,
            1 => PendKind::Pair,
            2 => PendKind::Wall,
            3 => PendKind::Outflow,
            _ => PendKind::WallDisk,
        };
        r.sched.push(Sched {
            pend: Pending {
                time: q.pend_time,
                kind,
                a: q.pend_a,
                b: q.pend_b,
            },
            cross: Crossing {
                time: q.cross_time,
                axis: q.cross_axis,
                forward: q.cross_forward,
            },
            coords: q.coords,
        });
        r.props.push(Props {
            mass: q.mass,
            spin: q.spin,
            last: q.last,
            collisions: q.collisions,
        });
        r.active.push(q.active);
    }
    r
}

/// Checks every index a particle record holds and every cell's members:
/// each active particle must be a member of exactly its own cell, and no
/// exited one of any.
fn validate_particles(cp: &Checkpoint, grid: &Grid) -> Result<(), EdError> {
    let n = cp.particles.len();
    let n_walls = cp.walls.len();
    let mut n_active = 0u64;
    for (i, q) in cp.particles.iter().enumerate() {
        let problem = |what: String| bad(format!("particle {i}: {what}"));
        match q.pend_kind {
            0 | 3 => {}
            1 if (q.pend_a as usize) < n => {}
            2 if (q.pend_a as usize) < n_walls => {}
            4 if (q.pend_a as usize) < cp.wall_disks.len() => {}
            4 => {
                return Err(problem(format!(
                    "wall disk {}, expected an index below {}",
                    q.pend_a,
                    cp.wall_disks.len()
                )))
            }
            1 => {
                return Err(problem(format!(
                    "pair partner {}, expected an index below {n}",
                    q.pend_a
                )))
            }
            2 => {
                return Err(problem(format!(
                    "wall {}, expected an index below {n_walls}",
                    q.pend_a
                )))
            }
            k => return Err(problem(format!("pending event kind {k}, expected 0 to 4"))),
        }
        if q.cross_axis > 1 {
            return Err(problem(format!(
                "crossing axis {}, expected 0 or 1",
                q.cross_axis
            )));
        }
        if !(q.mass > 0.0 && q.radius > 0.0) {
            return Err(problem(format!(
                "mass {} kg and radius {} m, expected both > 0",
                q.mass, q.radius
            )));
        }
        if q.active {
            n_active += 1;
            let c = q.coords.map(|x| x as usize);
            if c[0] >= grid.n[0] || c[1] >= grid.n[1] || grid.index(c) != q.cell as usize {
                return Err(problem(format!(
                    "cell {} at ({}, {}), expected a cell of the {} x {} grid matching its coordinates",
                    q.cell, c[0], c[1], grid.n[0], grid.n[1]
                )));
            }
        }
    }
    if n_active != cp.n_active {
        return Err(bad(format!(
            "{n_active} active particles, expected the recorded count {}",
            cp.n_active
        )));
    }
    validate_cells(cp)
}

/// Checks the cells' members: each active particle is a member of exactly
/// its own cell, no exited one of any.
fn validate_cells(cp: &Checkpoint) -> Result<(), EdError> {
    let n = cp.particles.len();
    let mut seen = vec![false; n];
    for (c, members) in cp.cells.iter().enumerate() {
        for &j in members {
            let Some(q) = cp.particles.get(j as usize) else {
                return Err(bad(format!(
                    "cell {c} holds particle {j}, expected an index below {n}"
                )));
            };
            if seen[j as usize] || !q.active || q.cell as usize != c {
                return Err(bad(format!(
                    "cell {c} holds particle {j} wrongly, expected each active particle once, in its own cell"
                )));
            }
            seen[j as usize] = true;
        }
    }
    if let Some(i) = (0..n).find(|&i| cp.particles[i].active && !seen[i]) {
        return Err(bad(format!(
            "active particle {i} is in no cell list, expected it in its cell's"
        )));
    }
    Ok(())
}

/// The neighbour lists of a checkpoint, checked: the layout, every list's
/// length against the capacity, every entry's index and image code, every
/// centre finite.
fn lists_from(l: &ListsRecord, n: usize, grid: &Grid) -> Result<NbLists, EdError> {
    let lines = usize::try_from(l.lines).unwrap_or(usize::MAX);
    let words = n.checked_mul(lines).and_then(|x| x.checked_mul(16));
    if lines == 0 || words != Some(l.words.len()) || l.cap != l.lines * 16 - 1 {
        return Err(bad(format!(
            "neighbour lists of {} lines per disk, capacity {} and {} words, expected at least one line, a capacity of 16 words per line less one and 16 words per line and disk ({n} disks)",
            l.lines,
            l.cap,
            l.words.len()
        )));
    }
    if l.centres.len() != n || !l.centres.iter().flatten().all(|x| x.is_finite()) {
        return Err(bad(format!(
            "{} shell centres, expected one finite centre per disk ({n})",
            l.centres.len()
        )));
    }
    if !(l.delta > 0.0 && l.delta.is_finite() && l.reach >= 2.0 * l.delta && l.reach.is_finite()) {
        return Err(bad(format!(
            "shell half-width {} m and criterion {} m, expected a finite half-width > 0 and a criterion of at least twice it",
            l.delta, l.reach
        )));
    }
    let mut nb = NbLists::new(l.delta, l.reach, lines * 16 - 1, n, grid);
    for (i, chunk) in l.words.chunks(lines * 16).enumerate() {
        let len = chunk[0] as usize;
        if len > lines * 16 - 1 {
            return Err(bad(format!(
                "particle {i}: neighbour list of {len} entries, expected at most {}",
                lines * 16 - 1
            )));
        }
        for &e in &chunk[1..1 + len] {
            if (e & NB_MASK) as usize >= n || e >> NB_BITS > 8 {
                return Err(bad(format!(
                    "particle {i}: neighbour entry {e:#x}, expected a disk below {n} and an image code 0 to 8"
                )));
            }
        }
        for (k, &x) in chunk.iter().enumerate() {
            nb.data[i * lines + k / 16].0[k % 16] = x;
        }
    }
    for (c, &x) in nb.centre.iter_mut().zip(&l.centres) {
        *c = Vec2::from_array(x);
    }
    Ok(nb)
}

fn bad(reason: impl Into<String>) -> EdError {
    EdError::Checkpoint(reason.into())
}
