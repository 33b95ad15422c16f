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

use serde::{Deserialize, Serialize};

use super::*;
use crate::cells::GridParts;
use crate::{CollapseGuard, Neighbours, QueueKind};

/// The first bytes of every checkpoint.
const MAGIC: &[u8; 8] = b"EDCKPT\r\n";
/// The format version this build writes and reads.
const VERSION: u32 = 4;
/// Bytes before the body: magic, version, length, checksum.
const HEADER: usize = 8 + 4 + 8 + 8;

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

    /// The checkpoint as bytes (format in the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(256 + 160 * self.particles.len()));
        self.write_body(&mut w);
        let body = w.0;
        let mut out = Vec::with_capacity(HEADER + body.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(body.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a(&body).to_le_bytes());
        out.extend_from_slice(&body);
        out
    }

    /// Reads what [`Checkpoint::to_bytes`] wrote. A foreign file (no magic
    /// header), another format version, a truncated or corrupted file (the
    /// length or checksum disagree) or trailing bytes are an
    /// [`EdError::Checkpoint`]. The contents are checked for consistency
    /// only by [`Engine::from_checkpoint`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, EdError> {
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(bad(
                "not an engine checkpoint: the file does not start with the magic header \"EDCKPT\\r\\n\"",
            ));
        }
        if bytes.len() < HEADER {
            return Err(bad(format!(
                "truncated: {} bytes, expected at least the {HEADER}-byte header",
                bytes.len()
            )));
        }
        let u64_at = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().expect("8 bytes"));
        let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if version != VERSION {
            return Err(bad(format!(
                "format version {version}, expected version {VERSION} (written by another build of the engine)"
            )));
        }
        let len = u64_at(12);
        let body = &bytes[HEADER..];
        if len != body.len() as u64 {
            return Err(bad(format!(
                "the body has {} bytes, expected {len} (a truncated or extended file)",
                body.len()
            )));
        }
        let sum = u64_at(20);
        if fnv1a(body) != sum {
            return Err(bad(
                "checksum mismatch: the body is corrupted, expected the FNV-1a checksum of the header",
            ));
        }
        let mut r = Reader { buf: body, pos: 0 };
        let cp = Self::read_body(&mut r)?;
        if r.pos != body.len() {
            return Err(bad(format!(
                "{} bytes left after the last field, expected none",
                body.len() - r.pos
            )));
        }
        Ok(cp)
    }

    fn write_body(&self, w: &mut Writer) {
        let p = &self.params;
        w.f64(p.t_c);
        w.u8(match p.queue {
            QueueKind::BinaryHeap => 0,
            QueueKind::Tournament => 1,
            QueueKind::Calendar => 2,
        });
        w.bool(p.collapse_guard.enabled);
        w.f64(p.collapse_guard.window_events_per_particle);
        w.f64(p.collapse_guard.max_event_rate_hz);
        let (kind, shell) = match p.neighbours {
            Neighbours::CellList => (0, 0.0),
            Neighbours::List { shell } => (1, shell),
            Neighbours::Auto => (2, 0.0),
        };
        w.u8(kind);
        w.f64(shell);
        w.bool(p.renumber);
        w.f64(self.now);
        w.f64s(&self.gravity);
        w.bool(self.outflow_y.is_some());
        w.f64(self.outflow_y.unwrap_or(0.0));
        w.material(&self.disk_material);
        w.len(self.walls.len());
        for wall in &self.walls {
            w.f64s(&wall.normal);
            w.f64(wall.offset);
            w.material(&wall.material);
            w.bool(wall.active);
        }
        w.len(self.wall_disks.len());
        for d in &self.wall_disks {
            w.f64s(&d.pos);
            w.f64(d.radius);
            w.u64(d.wall);
        }
        let g = &self.grid;
        w.f64s(&g.origin);
        w.f64s(&g.width);
        for a in 0..2 {
            w.u64(g.n[a]);
            w.bool(g.periodic[a]);
            w.f64(g.period[a]);
            w.len(g.edges[a].len());
            w.f64s(&g.edges[a]);
        }
        w.len(self.cells.len());
        for members in &self.cells {
            w.len(members.len());
            for &i in members {
                w.u32(i);
            }
        }
        w.len(self.particles.len());
        for q in &self.particles {
            w.f64s(&q.pos);
            w.f64s(&q.vel);
            w.f64(q.t);
            w.f64(q.radius);
            w.u32(q.version);
            w.u32(q.cell);
            w.f64(q.pend_time);
            w.u8(q.pend_kind);
            w.u32(q.pend_a);
            w.u32(q.pend_b);
            w.f64(q.cross_time);
            w.u8(q.cross_axis);
            w.bool(q.cross_forward);
            w.u32(q.coords[0]);
            w.u32(q.coords[1]);
            w.f64(q.mass);
            w.f64(q.spin);
            w.f64(q.last);
            w.u64(q.collisions);
            w.bool(q.active);
            w.u32(q.id);
        }
        for s in self.stats {
            w.u64(s);
        }
        w.u64(self.n_active);
        w.f64(self.guard_start);
        w.u64(self.guard_events);
        w.u64(self.guard_window);
        w.bool(self.lists.is_some());
        if let Some(l) = &self.lists {
            w.f64(l.delta);
            w.f64(l.reach);
            w.u64(l.lines);
            w.u64(l.cap);
            w.len(l.words.len());
            for &x in &l.words {
                w.u32(x);
            }
            w.len(l.centres.len());
            for c in &l.centres {
                w.f64s(c);
            }
        }
    }

    fn read_body(r: &mut Reader) -> Result<Checkpoint, EdError> {
        let t_c = r.f64("t_c")?;
        let queue = match r.u8("queue kind")? {
            0 => QueueKind::BinaryHeap,
            1 => QueueKind::Tournament,
            2 => QueueKind::Calendar,
            k => {
                return Err(bad(format!(
                    "queue kind {k}, expected 0 (heap), 1 (tournament) or 2 (calendar)"
                )))
            }
        };
        let collapse_guard = CollapseGuard {
            enabled: r.bool("collapse guard switch")?,
            window_events_per_particle: r.f64("collapse guard window")?,
            max_event_rate_hz: r.f64("collapse guard ceiling")?,
        };
        let neighbours = match (r.u8("neighbour search")?, r.f64("shell")?) {
            (0, _) => Neighbours::CellList,
            (1, shell) => Neighbours::List { shell },
            (2, _) => Neighbours::Auto,
            (k, _) => {
                return Err(bad(format!(
                    "neighbour search {k}, expected 0 (cell list), 1 (lists) or 2 (auto)"
                )))
            }
        };
        let renumber = r.bool("renumbering switch")?;
        let params = EdParams {
            t_c,
            queue,
            collapse_guard,
            neighbours,
            renumber,
        };
        let now = r.f64("time")?;
        let gravity = r.f64x2("gravity")?;
        let has_outflow = r.bool("outflow switch")?;
        let level = r.f64("outflow level")?;
        let outflow_y = has_outflow.then_some(level);
        let disk_material = r.material("disk material")?;
        let n_walls = r.len("walls", 8 * 6 + 1)?;
        let mut walls = Vec::with_capacity(n_walls);
        for _ in 0..n_walls {
            walls.push(WallRecord {
                normal: r.f64x2("wall normal")?,
                offset: r.f64("wall offset")?,
                material: r.material("wall material")?,
                active: r.bool("wall switch")?,
            });
        }
        let n_wall_disks = r.len("wall disks", 32)?;
        let mut wall_disks = Vec::with_capacity(n_wall_disks);
        for _ in 0..n_wall_disks {
            wall_disks.push(WallDiskRecord {
                pos: r.f64x2("wall disk position")?,
                radius: r.f64("wall disk radius")?,
                wall: r.u64("wall disk's wall")?,
            });
        }
        let origin = r.f64x2("grid origin")?;
        let width = r.f64x2("grid cell width")?;
        let mut n = [0; 2];
        let mut periodic = [false; 2];
        let mut period = [0.0; 2];
        let mut edges = [Vec::new(), Vec::new()];
        for a in 0..2 {
            n[a] = r.u64("grid cell count")?;
            periodic[a] = r.bool("grid periodicity")?;
            period[a] = r.f64("grid period")?;
            let k = r.len("grid edges", 8)?;
            edges[a] = (0..k)
                .map(|_| r.f64("grid edge"))
                .collect::<Result<_, _>>()?;
        }
        let grid = GridParts {
            origin,
            width,
            edges,
            n,
            periodic,
            period,
        };
        let n_cells = r.len("cells", 8)?;
        let mut cells = Vec::with_capacity(n_cells);
        for _ in 0..n_cells {
            let m = r.len("cell members", 4)?;
            cells.push(
                (0..m)
                    .map(|_| r.u32("cell member"))
                    .collect::<Result<Vec<_>, _>>()?,
            );
        }
        let n_particles = r.len("particles", 128)?;
        let mut particles = Vec::with_capacity(n_particles);
        for _ in 0..n_particles {
            particles.push(ParticleRecord {
                pos: r.f64x2("position")?,
                vel: r.f64x2("velocity")?,
                t: r.f64("particle time")?,
                radius: r.f64("radius")?,
                version: r.u32("collision counter")?,
                cell: r.u32("cell")?,
                pend_time: r.f64("pending event time")?,
                pend_kind: r.u8("pending event kind")?,
                pend_a: r.u32("pending event partner")?,
                pend_b: r.u32("pending event counter")?,
                cross_time: r.f64("crossing time")?,
                cross_axis: r.u8("crossing axis")?,
                cross_forward: r.bool("crossing direction")?,
                coords: [r.u32("cell column")?, r.u32("cell row")?],
                mass: r.f64("mass")?,
                spin: r.f64("spin")?,
                last: r.f64("last collision time")?,
                collisions: r.u64("collision count")?,
                active: r.bool("activity")?,
                id: r.u32("scene index")?,
            });
        }
        let mut stats = [0; 8];
        for s in &mut stats {
            *s = r.u64("stats")?;
        }
        let n_active = r.u64("active count")?;
        let guard_start = r.f64("guard window start")?;
        let guard_events = r.u64("guard window events")?;
        let guard_window = r.u64("guard window length")?;
        let lists = if r.bool("neighbour-list switch")? {
            let delta = r.f64("shell half-width")?;
            let reach = r.f64("list criterion")?;
            let lines = r.u64("list lines")?;
            let cap = r.u64("list capacity")?;
            let k = r.len("list words", 4)?;
            let words = (0..k)
                .map(|_| r.u32("list word"))
                .collect::<Result<_, _>>()?;
            let k = r.len("shell centres", 16)?;
            let centres = (0..k)
                .map(|_| r.f64x2("shell centre"))
                .collect::<Result<_, _>>()?;
            Some(ListsRecord {
                delta,
                reach,
                lines,
                cap,
                words,
                centres,
            })
        } else {
            None
        };
        Ok(Checkpoint {
            params,
            now,
            gravity,
            outflow_y,
            disk_material,
            walls,
            wall_disks,
            grid,
            cells,
            particles,
            lists,
            stats,
            n_active,
            guard_start,
            guard_events,
            guard_window,
        })
    }
}

impl Engine {
    /// The engine's full state (see [`Checkpoint`]); does not change the
    /// engine. Resume with [`Engine::from_checkpoint`].
    pub fn checkpoint(&self) -> Checkpoint {
        let n = self.props.len();
        let particles = (0..n)
            .map(|i| {
                let (k, s, p) = (&self.kin[i], &self.sched[i], &self.props[i]);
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
                    active: self.active[i],
                    id: k.id,
                }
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
        // Stored wrapped: taken as they are, bit for bit.
        let wall_disks = WallDisks::from_wrapped(disks, &grid, &walls);
        let g = Vec2::from_array(cp.gravity);
        let ghost = n as u32;
        let cells = CellSlots::from_lists(&cp.cells, 4, ghost).ok_or_else(|| {
            bad(
                "a cell holds more disks than an engine's cell can take, expected no more than a running engine holds"
                    .to_string(),
            )
        })?;
        let mut kin = huge_with_capacity(n + 1);
        let mut props = huge_with_capacity(n);
        let mut sched = huge_with_capacity(n);
        let mut active = Vec::with_capacity(n);
        let mut queue = Queue::new(cp.params.queue, n);
        for (i, q) in cp.particles.iter().enumerate() {
            kin.push(Kin {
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
            let s = Sched {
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
            };
            // Exactly what `schedule` (or `exit`) last set for this slot.
            let t = if q.active {
                s.pend.time.min(s.cross.time)
            } else {
                f64::INFINITY
            };
            queue.set(i, t);
            sched.push(s);
            props.push(Props {
                mass: q.mass,
                spin: q.spin,
                last: q.last,
                collisions: q.collisions,
            });
            active.push(q.active);
        }
        kin.push(Kin {
            pos: Vec2::NAN,
            vel: Vec2::ZERO,
            t: 0.0,
            radius: 0.0,
            version: 0,
            cell: u32::MAX,
            id: u32::MAX,
        });
        let [events, pair_collisions, wall_collisions, wall_disk_collisions, cell_crossings, stale_events, exits, shell_exits] =
            cp.stats;
        let nb = match &cp.lists {
            Some(l) => lists_from(l, n, &grid)?,
            None => NbLists::default(),
        };
        let a_max = cp.particles.iter().map(|q| q.radius).fold(0.0, f64::max);
        // The scene indices must be a permutation of 0..n.
        let mut slot_of = vec![NONE; n];
        for (i, q) in cp.particles.iter().enumerate() {
            match slot_of.get_mut(q.id as usize) {
                Some(s) if *s == NONE => *s = i as u32,
                _ => {
                    return Err(bad(format!(
                        "particle {i}: scene index {}, expected each index below {n} once",
                        q.id
                    )))
                }
            }
        }
        Ok(Engine {
            params: cp.params,
            g,
            half_g: 0.5 * g,
            has_gravity: g != Vec2::ZERO,
            walls,
            wall_disks,
            disk_material: cp.disk_material,
            outflow_y: cp.outflow_y,
            grid,
            cells,
            scratch: Vec::new(),
            ghost,
            kin,
            lists: cp.lists.is_some(),
            nb,
            a_max,
            slot_of,
            props,
            active,
            sched,
            queue,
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
        })
    }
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
    let mut data = vec![Line([0; 16]); n * lines];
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
            data[i * lines + k / 16].0[k % 16] = x;
        }
    }
    let nb = NbLists {
        delta: l.delta,
        reach: l.reach,
        lines,
        cap: lines * 16 - 1,
        data,
        centre: l.centres.iter().map(|&c| Vec2::from_array(c)).collect(),
        shifts: image_shifts(grid),
    };
    Ok(nb)
}

fn bad(reason: impl Into<String>) -> EdError {
    EdError::Checkpoint(reason.into())
}

/// FNV-1a, 64 bits: a cheap guard against corrupted bytes (not against
/// tampering).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn bool(&mut self, x: bool) {
        self.0.push(u8::from(x));
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn len(&mut self, x: usize) {
        self.u64(x as u64);
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    fn f64s(&mut self, xs: &[f64]) {
        for &x in xs {
            self.f64(x);
        }
    }
    fn material(&mut self, m: &Material) {
        self.f64s(&[m.eps, m.mu, m.beta0]);
    }
}

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take<const K: usize>(&mut self, what: &str) -> Result<[u8; K], EdError> {
        match self.buf.get(self.pos..self.pos + K) {
            Some(b) => {
                self.pos += K;
                Ok(b.try_into().expect("K bytes"))
            }
            None => Err(bad(format!(
                "truncated at byte {} of the body while reading the {what}, expected {K} more bytes",
                self.pos
            ))),
        }
    }
    fn u8(&mut self, what: &str) -> Result<u8, EdError> {
        Ok(self.take::<1>(what)?[0])
    }
    fn bool(&mut self, what: &str) -> Result<bool, EdError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            k => Err(bad(format!("{what} is {k}, expected 0 or 1"))),
        }
    }
    fn u32(&mut self, what: &str) -> Result<u32, EdError> {
        Ok(u32::from_le_bytes(self.take(what)?))
    }
    fn u64(&mut self, what: &str) -> Result<u64, EdError> {
        Ok(u64::from_le_bytes(self.take(what)?))
    }
    fn f64(&mut self, what: &str) -> Result<f64, EdError> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    fn f64x2(&mut self, what: &str) -> Result<[f64; 2], EdError> {
        Ok([self.f64(what)?, self.f64(what)?])
    }
    fn material(&mut self, what: &str) -> Result<Material, EdError> {
        Ok(Material::new(
            self.f64(what)?,
            self.f64(what)?,
            self.f64(what)?,
        ))
    }
    /// A count of items of at least `item_bytes` each, checked against the
    /// bytes left so a damaged count cannot ask for a huge allocation.
    fn len(&mut self, what: &str, item_bytes: usize) -> Result<usize, EdError> {
        let k = self.u64(what)?;
        let left = (self.buf.len() - self.pos) as u64;
        if k.saturating_mul(item_bytes as u64) > left {
            return Err(bad(format!(
                "{k} {what} announced but only {left} bytes left, expected at most {} (a truncated or damaged file)",
                left / item_bytes as u64
            )));
        }
        Ok(k as usize)
    }
}
