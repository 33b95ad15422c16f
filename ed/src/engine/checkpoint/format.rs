//! The checkpoint byte format ([`Checkpoint::to_bytes`],
//! [`Checkpoint::from_bytes`]): the crate's own, little endian, every
//! `f64` as its raw bits; the layout is in the parent module's docs and
//! in docs/ed.md "Checkpoints". Reading checks every length against the
//! bytes left before anything is allocated.

use scene::container::{Container, ContainerError, Layout};
use scene::Material;

use super::{bad, Checkpoint, ListsRecord, ParticleRecord, WallDiskRecord, WallRecord};
use crate::cells::GridParts;
use crate::{CollapseGuard, EdError, EdParams, Neighbours, QueueKind};

/// The container: magic "EDCKPT\r\n", version 4 (the one this build
/// writes and reads), then body length and FNV-1a of the body, then the
/// body (`scene::container`, header layout).
const CONTAINER: Container = Container::new(*b"EDCKPT\r\n", 4, Layout::Header);

impl Checkpoint {
    /// The checkpoint as bytes (format in the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(256 + 160 * self.particles.len()));
        self.write_body(&mut w);
        CONTAINER.seal(&w.0)
    }

    /// Reads what [`Checkpoint::to_bytes`] wrote. A foreign file (no magic
    /// header), another format version, a truncated or corrupted file (the
    /// length or checksum disagree) or trailing bytes are an
    /// [`EdError::Checkpoint`]. The contents are checked for consistency
    /// only by [`crate::Engine::from_checkpoint`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, EdError> {
        let body = CONTAINER.open(bytes).map_err(container_fault)?;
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
        write_params(w, &self.params);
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
        write_grid(w, &self.grid);
        w.len(self.cells.len());
        for members in &self.cells {
            w.len(members.len());
            for &i in members {
                w.u32(i);
            }
        }
        w.len(self.particles.len());
        for q in &self.particles {
            q.write(w);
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
            l.write(w);
        }
    }

    fn read_body(r: &mut Reader) -> Result<Checkpoint, EdError> {
        let params = read_params(r)?;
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
        let grid = read_grid(r)?;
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
            particles.push(ParticleRecord::read(r)?);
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
            Some(ListsRecord::read(r)?)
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

/// The parameters, in the body's order.
fn write_params(w: &mut Writer, p: &EdParams) {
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
}

fn read_params(r: &mut Reader) -> Result<EdParams, EdError> {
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
    Ok(EdParams {
        t_c,
        queue,
        collapse_guard,
        neighbours,
        renumber,
    })
}

/// The cell grid's parts.
fn write_grid(w: &mut Writer, g: &GridParts) {
    w.f64s(&g.origin);
    w.f64s(&g.width);
    for a in 0..2 {
        w.u64(g.n[a]);
        w.bool(g.periodic[a]);
        w.f64(g.period[a]);
        w.len(g.edges[a].len());
        w.f64s(&g.edges[a]);
    }
}

fn read_grid(r: &mut Reader) -> Result<GridParts, EdError> {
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
    Ok(GridParts {
        origin,
        width,
        edges,
        n,
        periodic,
        period,
    })
}

impl ParticleRecord {
    fn write(&self, w: &mut Writer) {
        w.f64s(&self.pos);
        w.f64s(&self.vel);
        w.f64(self.t);
        w.f64(self.radius);
        w.u32(self.version);
        w.u32(self.cell);
        w.f64(self.pend_time);
        w.u8(self.pend_kind);
        w.u32(self.pend_a);
        w.u32(self.pend_b);
        w.f64(self.cross_time);
        w.u8(self.cross_axis);
        w.bool(self.cross_forward);
        w.u32(self.coords[0]);
        w.u32(self.coords[1]);
        w.f64(self.mass);
        w.f64(self.spin);
        w.f64(self.last);
        w.u64(self.collisions);
        w.bool(self.active);
        w.u32(self.id);
    }

    fn read(r: &mut Reader) -> Result<ParticleRecord, EdError> {
        Ok(ParticleRecord {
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
        })
    }
}

impl ListsRecord {
    fn write(&self, w: &mut Writer) {
        w.f64(self.delta);
        w.f64(self.reach);
        w.u64(self.lines);
        w.u64(self.cap);
        w.len(self.words.len());
        for &x in &self.words {
            w.u32(x);
        }
        w.len(self.centres.len());
        for c in &self.centres {
            w.f64s(c);
        }
    }

    fn read(r: &mut Reader) -> Result<ListsRecord, EdError> {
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
        Ok(ListsRecord {
            delta,
            reach,
            lines,
            cap,
            words,
            centres,
        })
    }
}

/// The engine's message for what the container refused; bytes shorter
/// than the magic are foreign, as they cannot show the magic.
fn container_fault(e: ContainerError) -> EdError {
    let header = CONTAINER.head_len();
    match e {
        ContainerError::Foreign | ContainerError::Truncated { len: 0..=7, .. } => bad(
            "not an engine checkpoint: the file does not start with the magic header \"EDCKPT\\r\\n\"",
        ),
        ContainerError::Truncated { len, .. } => bad(format!(
            "truncated: {len} bytes, expected at least the {header}-byte header"
        )),
        ContainerError::Version { found, expected } => bad(format!(
            "format version {found}, expected version {expected} (written by another build of the engine)"
        )),
        ContainerError::Length { announced, found } => bad(format!(
            "the body has {found} bytes, expected {announced} (a truncated or extended file)"
        )),
        ContainerError::Checksum => bad(
            "checksum mismatch: the body is corrupted, expected the FNV-1a checksum of the header",
        ),
    }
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
