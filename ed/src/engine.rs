//! The engine loop: ties prediction, rules, cells and the queue together.
//!
//! The loop is DynamO's defensive one, in Smallenburg's one-pending-event-
//! per-particle layout (docs/ed.md has the full design):
//!
//! 1. take the earliest slot from the queue;
//! 2. validate its event (a pair event records the partner's collision
//!    counter; a changed counter means the partner's trajectory changed, the
//!    event is stale, and the particle is re-predicted instead);
//! 3. bring the particles involved up to date (each carries its own time:
//!    delayed state update, docs/model.md section 2);
//! 4. process: Walton's rule ([`crate::rules`], docs/model.md section 3) with
//!    the TC model (section 4), a cell crossing, or an exit;
//! 5. re-predict the particles involved ([`crate::predict`]) and reschedule.
//!
//! Each particle's slot holds the earlier of two things: its best
//! *trajectory* event (pair, wall, outflow) and its next cell crossing. A
//! crossing keeps the best trajectory event (still valid, or stale and
//! caught when it comes up) and only scans the three newly adjacent cells.
//!
//! Neighbour search ([`crate::Neighbours`], docs/ed.md): the 3 x 3 cells
//! of the cell list, or the disk's neighbour list (Smallenburg 2022): all
//! disks that can touch it while both stay within square shells of
//! half-width `delta` around their last rebuild positions (the distance
//! from `c_i - c_j` to `[-2 delta, 2 delta]^2` below `a_i + a_j`). With
//! lists the crossing is replaced by the shell exit (the same
//! interval-exit problem, docs/model.md section 2), at which the list is
//! rebuilt from a grid of shell centres and only the new entries are
//! evaluated. Disks are numbered inside in Morton order of their cells
//! ([`crate::EdParams::renumber`]); the API speaks scene indices.
//!
//! Sustained contact with an immobile partner (flat wall or wall disk):
//! with the TC model on and gravity pressing the disk in (`g_n = g . n <
//! 0`), a collision leaves the disk with a normal speed of at least
//! `v_min = |g_n| t_c`, so it comes back `2 t_c` later instead of at the
//! same instant (Walton's rule gives no impulse at `v_n = 0`); the energy
//! this adds, at most `m v_min^2 / 2` per collision, is reported as
//! negative `energy_lost` (docs/ed.md "Sustained contact with immobile
//! partners").
//!
//! A collapse guard counts events per window and stops the run with
//! [`EdError::InelasticCollapse`] when their rate runs away.

use scene::{CollisionRecord, Material, Partner, Scene, Snapshot, Vec2};

mod checkpoint;
mod rescale;
mod slots;
mod wall_disks;

pub use checkpoint::Checkpoint;
use slots::CellSlots;
use wall_disks::WallDisks;

use crate::cells::{Grid, Lists, NONE};
use crate::mem::{huge_vec, huge_with_capacity};
use crate::predict::{self, PairScan};
use crate::queue::{EventQueue, Queue};
use crate::rules::{self, Body};
use crate::{Axis, EdError, EdParams, Event, EventKind, Neighbours, Observer};

/// The hot part of a particle's state (one cache line).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Kin {
    /// Position at time `t`, in the frame of its cell (wrapped), m.
    pos: Vec2,
    /// Velocity at time `t`, m/s.
    vel: Vec2,
    /// The particle's own time, s.
    t: f64,
    /// Radius, m.
    radius: f64,
    /// Collision counter for invalidation: bumped whenever the trajectory
    /// changes (collision, exit).
    version: u32,
    /// Linear index of its cell.
    cell: u32,
    /// Its index in the scene (the engine numbers disks in spatial order,
    /// see [`EdParams::renumber`]; every id the API shows is this one).
    id: u32,
}

/// A particle's best trajectory event, as the loop reads it
/// (`WallDisk(k)`: an index into the engine's wall disks).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pend {
    None,
    Pair { j: u32, version: u32 },
    Wall(u32),
    Outflow,
    WallDisk(u32),
}

/// The kind of a [`Pending`] event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
enum PendKind {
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
struct Pending {
    time: f64,
    kind: PendKind,
    a: u32,
    b: u32,
}

impl Pending {
    const NONE: Pending = Pending {
        time: f64::INFINITY,
        kind: PendKind::None,
        a: 0,
        b: 0,
    };

    fn new(time: f64, what: Pend) -> Self {
        let (kind, a, b) = match what {
            Pend::None => (PendKind::None, 0, 0),
            Pend::Pair { j, version } => (PendKind::Pair, j, version),
            Pend::Wall(w) => (PendKind::Wall, w, 0),
            Pend::Outflow => (PendKind::Outflow, 0, 0),
            Pend::WallDisk(k) => (PendKind::WallDisk, k, 0),
        };
        Self { time, kind, a, b }
    }

    fn what(&self) -> Pend {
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
struct Crossing {
    time: f64,
    axis: u8,
    forward: bool,
}

impl Crossing {
    const NONE: Crossing = Crossing {
        time: f64::INFINITY,
        axis: 0,
        forward: false,
    };
}

/// A particle's scheduling state, kept together (40 bytes: its parts are
/// packed to 4-byte alignment): its best trajectory event, its next
/// crossing and its cell.
#[derive(Debug, Clone, Copy)]
struct Sched {
    pend: Pending,
    cross: Crossing,
    coords: [u32; 2],
}

// The record sizes the memory budget counts on (docs/performance.md).
const _: () = assert!(std::mem::size_of::<Kin>() == 64 && std::mem::size_of::<Sched>() == 40);

/// What only collisions need: kept apart from the hot free-flight data,
/// together so a collision touches one line per disk.
#[derive(Debug, Clone, Copy)]
struct Props {
    /// Mass, kg.
    mass: f64,
    /// Spin, rad/s.
    spin: f64,
    /// Time of the last collision, s (`-inf` before the first).
    last: f64,
    /// Collisions so far (pair and wall).
    collisions: u64,
}

/// Bits of a neighbour entry holding the index; the image code sits above.
const NB_BITS: u32 = 28;
/// Mask of the index part of a neighbour entry.
const NB_MASK: u32 = (1 << NB_BITS) - 1;

/// The image code of a shift (each component `-period`, `0` or `+period`):
/// `(sx + 1) + 3 (sy + 1)` with `sx, sy` the signs; `8 - code` is the
/// opposite shift's.
#[inline]
fn shift_code(s: Vec2) -> u32 {
    let sign = |x: f64| -> u32 {
        if x > 0.0 {
            2
        } else if x < 0.0 {
            0
        } else {
            1
        }
    };
    sign(s.x) + 3 * sign(s.y)
}

/// The order in which the engine numbers the scene's disks: by the Morton
/// (Z-order) index of their cells, so that disks near in space sit near in
/// memory (their records share pages and hardware-prefetched lines), ties
/// and everything with `renumber` off in scene order.
fn spatial_order(scene: &Scene, grid: &Grid, renumber: bool) -> Vec<u32> {
    let mut order: Vec<u32> = (0..scene.disks.len() as u32).collect();
    if renumber {
        let key = |k: u32| {
            let c = grid.coords_of(grid.wrap(scene.disks[k as usize].pos));
            morton(c[0] as u32, c[1] as u32)
        };
        order.sort_by_cached_key(|&k| (key(k), k));
    }
    order
}

/// Interleaves the bits of `x` (even) and `y` (odd): the Morton index.
fn morton(x: u32, y: u32) -> u64 {
    let spread = |v: u32| -> u64 {
        let mut v = u64::from(v);
        v = (v | (v << 16)) & 0x0000_ffff_0000_ffff;
        v = (v | (v << 8)) & 0x00ff_00ff_00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333_3333_3333;
        v = (v | (v << 1)) & 0x5555_5555_5555_5555;
        v
    };
    spread(x) | (spread(y) << 1)
}

/// The neighbour search [`Neighbours::Auto`] stands for in `scene`: lists
/// when the packing fraction of the disks' bounding box (the period along
/// periodic axes) reaches [`Neighbours::AUTO_PHI`].
fn resolve_neighbours(scene: &Scene, n: Neighbours) -> Neighbours {
    if n != Neighbours::Auto {
        return n;
    }
    let (mut lo, mut hi) = (Vec2::INFINITY, Vec2::NEG_INFINITY);
    let mut area = 0.0;
    for d in &scene.disks {
        let a = d.radius();
        lo = lo.min(d.pos - Vec2::splat(a));
        hi = hi.max(d.pos + Vec2::splat(a));
        area += std::f64::consts::PI * a * a;
    }
    let mut size = hi - lo;
    if scene.periodic.x {
        size.x = scene.domain.max.x - scene.domain.min.x;
    }
    if scene.periodic.y {
        size.y = scene.domain.max.y - scene.domain.min.y;
    }
    let box_area = size.x * size.y;
    if box_area > 0.0 && area / box_area >= Neighbours::AUTO_PHI {
        Neighbours::List {
            shell: Neighbours::DEFAULT_SHELL,
        }
    } else {
        Neighbours::CellList
    }
}

/// The largest neighbour-list capacity the engine accepts (entries per
/// disk; 64 cache lines): radii up to about 12 times apart at shell 0.1.
const MAX_LIST_CAP: usize = 1023;

/// Old entries a rebuild remembers to tell the new ones apart (larger
/// lists are scanned whole).
const OLD_MAX: usize = 32;

/// A rebuild's old entries and the new ones found.
struct Fresh {
    old: [u32; OLD_MAX],
    n_old: usize,
    new: [u32; OLD_MAX],
    n_new: usize,
    overflow: bool,
}

impl Fresh {
    #[inline]
    fn note(&mut self, e: u32) {
        if !self.old[..self.n_old].contains(&e) {
            if self.n_new < OLD_MAX {
                self.new[self.n_new] = e;
                self.n_new += 1;
            } else {
                self.overflow = true;
            }
        }
    }
}

/// The image shift of each code of [`shift_code`] on `grid`.
fn image_shifts(grid: &Grid) -> [Vec2; 9] {
    let mut shifts = [Vec2::ZERO; 9];
    for (code, s) in shifts.iter_mut().enumerate() {
        let (sx, sy) = ((code % 3) as f64 - 1.0, (code / 3) as f64 - 1.0);
        *s = Vec2::new(sx * grid.period(0), sy * grid.period(1));
    }
    shifts
}

/// One cache line of neighbour entries.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Line([u32; 16]);

/// Neighbour lists with a shell (Smallenburg 2022), [`Neighbours::List`].
///
/// Disk `i`'s list holds every disk `j` (with its periodic image) that can
/// touch `i` while both stay in their square shells of half-width `delta`
/// around their centres `c`: the distance from `c_i - c_j` to the square
/// `[-2 delta, 2 delta]^2` is below `a_i + a_j`. The lists are symmetric;
/// a rebuild removes `i` from its old neighbours' lists and adds it to the
/// new ones'. Each list is `lines` cache lines: the length, then entries
/// `j | code << NB_BITS` (see [`shift_code`]).
#[derive(Debug, Clone, Default)]
struct NbLists {
    /// Shell half-width, m.
    delta: f64,
    /// Twice the shell half-width with a round-off margin, m: the criterion.
    reach: f64,
    /// Lines per list.
    lines: usize,
    /// Entries per list.
    cap: usize,
    data: Vec<Line>,
    /// Each disk's shell centre: its position at its last rebuild, in its
    /// own frame. (Its link in the shell-centre grid is `Kin::next`.)
    centre: Vec<Vec2>,
    /// Image shift per code.
    shifts: [Vec2; 9],
}

impl NbLists {
    #[inline(always)]
    fn flat(&self) -> &[u32] {
        // SAFETY: `Line` is `repr(C)` over `[u32; 16]` with size 64 and
        // alignment 64, so `len` lines are exactly `16 len` contiguous,
        // initialised `u32`s.
        unsafe {
            std::slice::from_raw_parts(self.data.as_ptr().cast::<u32>(), self.data.len() * 16)
        }
    }

    #[inline(always)]
    fn flat_mut(&mut self) -> &mut [u32] {
        // SAFETY: as in `flat`, with the unique borrow of `data`.
        unsafe {
            std::slice::from_raw_parts_mut(
                self.data.as_mut_ptr().cast::<u32>(),
                self.data.len() * 16,
            )
        }
    }

    /// Disk `i`'s entries.
    #[inline(always)]
    fn list(&self, i: usize) -> &[u32] {
        let base = i * self.lines * 16;
        let f = self.flat();
        let n = f[base] as usize;
        &f[base + 1..base + 1 + n]
    }

    /// Appends an entry to `i`'s list; `false` if it is full.
    #[inline]
    fn push(&mut self, i: usize, e: u32) -> bool {
        let (base, cap) = (i * self.lines * 16, self.cap);
        let f = self.flat_mut();
        let n = f[base] as usize;
        if n >= cap {
            return false;
        }
        f[base + 1 + n] = e;
        f[base] = n as u32 + 1;
        true
    }

    /// Removes every entry naming `j` from `i`'s list (swap with the last).
    #[inline]
    fn remove_all(&mut self, i: usize, j: u32) {
        let base = i * self.lines * 16;
        let f = self.flat_mut();
        let mut n = f[base] as usize;
        let mut k = 0;
        while k < n {
            if f[base + 1 + k] & NB_MASK == j {
                n -= 1;
                f[base + 1 + k] = f[base + 1 + n];
            } else {
                k += 1;
            }
        }
        f[base] = n as u32;
    }

    /// Empties `i`'s list.
    #[inline]
    fn clear(&mut self, i: usize) {
        let base = i * self.lines * 16;
        self.flat_mut()[base] = 0;
    }
}

#[derive(Debug, Clone)]
struct WallState {
    normal: Vec2,
    /// `n . p0`: the wall line is `n . r = offset`.
    offset: f64,
    material: Material,
    active: bool,
}

/// Collapse-guard bookkeeping.
#[derive(Debug, Clone, Copy)]
struct GuardState {
    start: f64,
    events: u64,
    window: u64,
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
    params: EdParams,
    g: Vec2,
    half_g: Vec2,
    /// `g != 0`: predictions take the parabolic path (else a linear one,
    /// monomorphised, same results).
    has_gravity: bool,
    walls: Vec<WallState>,
    /// The immobile disks of rough walls, with their per-cell lists.
    wall_disks: WallDisks,
    disk_material: Material,
    outflow_y: Option<f64>,
    grid: Grid,
    /// The members of each cell.
    cells: CellSlots,
    /// The gather buffer of the scans (9 cells' slots).
    scratch: Vec<u32>,
    /// Index of the ghost record, `N`: one extra `Kin` with a NaN position,
    /// the value of the cells' unused slots (a valid record to read).
    ghost: u32,
    kin: Vec<Kin>,
    /// Neighbour lists ([`Neighbours::List`]); then `grid`, `cells`,
    /// `Kin::cell` and `Sched::coords` form the grid of shell centres
    /// instead of positions.
    lists: bool,
    nb: NbLists,
    /// Largest radius, m.
    a_max: f64,
    /// The engine's index of each scene disk (the inverse of `Kin::id`).
    slot_of: Vec<u32>,
    props: Vec<Props>,
    active: Vec<bool>,
    sched: Vec<Sched>,
    queue: Queue,
    now: f64,
    stats: Stats,
    n_active: usize,
    guard: GuardState,
}

/// The earliest pair candidate of a scan, kept in registers and updated
/// with conditional moves: whether a candidate is the earliest so far is
/// close to a coin flip, so a branch would be mispredicted often.
#[cfg(target_arch = "x86_64")]
struct Earliest {
    time: f64,
    j: u32,
    version: u32,
    /// The best time before the scan: a candidate was taken iff `time`
    /// is now below it (each one taken is strictly earlier).
    start: f64,
    nan: bool,
}

#[cfg(target_arch = "x86_64")]
impl Earliest {
    #[inline(always)]
    fn new(best: &Best) -> Self {
        Self {
            time: best.pend.time,
            j: best.pend.a,
            version: best.pend.b,
            start: best.pend.time,
            nan: false,
        }
    }

    /// Takes candidate `j` (collision counter `version`) at time `t` if
    /// `t < time` (exactly [`Best::pair`]'s rule; a NaN is never taken
    /// but noted).
    #[inline(always)]
    fn consider(&mut self, t: f64, j: u32, version: u32) {
        let (time, mut jj, mut ver) = (self.time, self.j, self.version);
        let new_time: f64;
        // SAFETY: register-only instructions (no memory, no stack):
        // `ucomisd time, t` sets "above" (CF = ZF = 0) exactly when
        // `time > t` with neither a NaN; the moves take `t`'s candidate
        // then; `minsd t, time` is `if t < time { t } else { time }`, left
        // in `t`'s register (the compiler renames instead of a move).
        unsafe {
            std::arch::asm!(
                "ucomisd {time}, {t}",
                "cmova {jj:e}, {j:e}",
                "cmova {ver:e}, {v:e}",
                "minsd {t}, {time}",
                time = in(xmm_reg) time,
                t = inout(xmm_reg) t => new_time,
                jj = inout(reg) jj,
                ver = inout(reg) ver,
                j = in(reg) j,
                v = in(reg) version,
                options(pure, nomem, nostack),
            );
        }
        (self.time, self.j, self.version) = (new_time, jj, ver);
        self.nan |= t.is_nan();
    }

    /// Writes the result into `best`.
    #[inline(always)]
    fn store(&self, best: &mut Best) {
        if self.time < self.start {
            best.pend = Pending {
                time: self.time,
                kind: PendKind::Pair,
                a: self.j,
                b: self.version,
            };
        }
        best.nan |= self.nan;
    }
}

/// Accumulates the earliest candidate and notices non-finite times.
struct Best {
    pend: Pending,
    nan: bool,
}

impl Best {
    /// A pair candidate `j` (collision counter `version`) that passed the
    /// scan's pre-test, with its contact time `t`: taken if it is earlier.
    #[inline(always)]
    fn pair(&mut self, scan: &mut PairScan, t: f64, j: u32, version: u32) {
        if t < self.pend.time {
            self.pend = Pending {
                time: t,
                kind: PendKind::Pair,
                a: j,
                b: version,
            };
            scan.improved(t);
        } else if t.is_nan() {
            self.nan = true;
        }
    }

    #[inline]
    fn consider(&mut self, time: f64, what: Pend) {
        if time < self.pend.time {
            self.pend = Pending::new(time, what);
        } else if time.is_nan() {
            self.nan = true;
        }
    }
}

impl Engine {
    /// Builds an engine from a scene (validated first) at time 0.
    pub fn new(scene: &Scene, params: EdParams) -> Result<Engine, EdError> {
        params.validate()?;
        scene.validate()?;
        if let (Some(y), true) = (scene.outflow_y, scene.periodic.y) {
            return Err(EdError::OutflowPeriodicY { outflow_y: y });
        }
        let n = scene.disks.len();
        let periodic = [scene.periodic.x, scene.periodic.y];
        let a_max = scene.max_radius();
        let (mut lists, mut delta) = match resolve_neighbours(scene, params.neighbours) {
            Neighbours::List { shell } => (true, shell * 2.0 * a_max),
            _ => (false, 0.0),
        };
        if lists && n >= NB_MASK as usize {
            return Err(EdError::TooManyDisks {
                n,
                max: NB_MASK as usize,
            });
        }
        // The criterion's `2 delta`, with a margin for a disk found a
        // round-off beyond its shell at its exit event.
        let mut reach = 2.0 * delta * (1.0 + 1e-6);
        // Capacity: a neighbour k of j has |c_k - c_j| < 2 a_max +
        // sqrt(2) reach and its centre within sqrt(2) delta of c_k, so
        // it lies within R = 2 a_max + 3 sqrt(2) delta' of c_j; the
        // concentric disks of radius a_min of those non-overlapping
        // disks are disjoint and inside radius R + a_min: at most
        // ((R + a_min) / a_min)^2 of them (one more for round-off).
        let a_min = scene
            .disks
            .iter()
            .map(|d| d.radius())
            .fold(f64::INFINITY, f64::min)
            .min(a_max);
        let big_r = 2.0 * a_max + 1.5 * std::f64::consts::SQRT_2 * reach + a_min;
        let bound = if n == 0 {
            1
        } else {
            (big_r / a_min).powi(2).min(1e12).floor() as usize + 1
        };
        // (Never more entries than disk images in the 3 x 3 cells.)
        let cap = bound.min(n.saturating_mul(9));
        if lists && bound > MAX_LIST_CAP {
            // Very unequal radii: lists would be long (and the 3 x 3 scan
            // serves such scenes as well).
            if params.neighbours != Neighbours::Auto {
                return Err(EdError::ListCapacity {
                    capacity: bound,
                    max: MAX_LIST_CAP,
                    a_min,
                    a_max,
                });
            }
            (lists, delta, reach) = (false, 0.0, 0.0);
        }
        let grid = Grid::new(
            scene.domain.min,
            scene.domain.max,
            periodic,
            // Cell lists: one diameter (or a disk and a wall disk); shell
            // centres: the criterion's range, and a wall disk's contact
            // distance plus the sqrt(2) delta a disk may be off its centre.
            if lists {
                (2.0 * a_max + reach)
                    .max(wall_disks::min_cell(scene) + std::f64::consts::SQRT_2 * 0.5 * reach)
                    * (1.0 + 1e-9)
            } else {
                wall_disks::min_cell(scene)
            },
            4 * n + 4096,
        );
        let order = spatial_order(scene, &grid, params.renumber);
        // The slots a cell starts with: Oler's bound for the members'
        // reference points, which are at least a contact distance apart
        // (less a round-off margin), shell centres up to 2 sqrt(2) delta
        // less (see `slots`).
        let gap = 2.0 * a_min * (1.0 - 1e-6) - 2.0 * std::f64::consts::SQRT_2 * delta;
        let w = grid.cell_width();
        let slots = if n == 0 {
            1
        } else {
            slots::oler_bound(w.x, w.y, gap).min(n)
        };
        let nb = if lists {
            let lines = (cap + 1).div_ceil(16);
            let shifts = image_shifts(&grid);
            NbLists {
                delta,
                reach,
                lines,
                cap: lines * 16 - 1,
                data: huge_vec(n * lines, Line([0; 16])),
                centre: huge_vec(n, Vec2::ZERO),
                shifts,
            }
        } else {
            NbLists::default()
        };
        let walls: Vec<WallState> = scene
            .walls
            .iter()
            .map(|w| WallState {
                normal: w.normal(),
                offset: w.normal().dot(w.point()),
                material: w.material,
                active: true,
            })
            .collect();
        let wall_disks = WallDisks::new(&scene.wall_disks, &grid, &walls);
        let mut e = Engine {
            params,
            wall_disks,
            g: scene.gravity,
            half_g: 0.5 * scene.gravity,
            has_gravity: scene.gravity != Vec2::ZERO,
            walls,
            disk_material: scene.material,
            outflow_y: scene.outflow_y,
            queue: Queue::new(params.queue, n),
            cells: CellSlots::new(grid.len(), slots, n as u32),
            scratch: Vec::new(),
            ghost: n as u32,
            grid,
            kin: huge_with_capacity(n + 1),
            lists,
            nb,
            a_max,
            slot_of: vec![0; n],
            props: {
                let mut p = huge_with_capacity(n);
                p.extend(
                    order
                        .iter()
                        .map(|&k| &scene.disks[k as usize])
                        .map(|d| Props {
                            mass: d.mass,
                            spin: d.spin,
                            last: f64::NEG_INFINITY,
                            collisions: 0,
                        }),
                );
                p
            },
            active: vec![true; n],
            sched: huge_vec(
                n,
                Sched {
                    pend: Pending::NONE,
                    cross: Crossing::NONE,
                    coords: [0, 0],
                },
            ),
            now: 0.0,
            stats: Stats::default(),
            n_active: n,
            guard: GuardState {
                start: 0.0,
                events: 0,
                window: 0,
            },
        };
        e.guard.window = e.guard_window();
        for (i, &k) in order.iter().enumerate() {
            let d = &scene.disks[k as usize];
            e.slot_of[k as usize] = i as u32;
            let pos = e.grid.wrap(d.pos);
            let c = e.grid.coords_of(pos);
            let cell = e.grid.index(c);
            e.sched[i].coords = c.map(|x| x as u32);
            e.kin.push(Kin {
                pos,
                vel: d.vel,
                t: 0.0,
                radius: d.radius(),
                version: 0,
                cell: cell as u32,
                id: k,
            });
            if lists {
                e.nb.centre[i] = pos;
            }
            e.cell_insert(cell, i)?;
        }
        e.kin.push(Kin {
            pos: Vec2::NAN,
            vel: Vec2::ZERO,
            t: 0.0,
            radius: 0.0,
            version: 0,
            cell: u32::MAX,
            id: u32::MAX,
        });
        if lists {
            for i in 0..n {
                let c = e.nb.centre[i];
                e.link(i, c, e.coords(i), i + 1, None)?;
            }
        }
        for i in 0..n {
            e.predict(i)?;
        }
        Ok(e)
    }

    // ----------------------------------------------------------------- API

    /// Processes the next event (skipping stale ones, which are counted in
    /// [`Stats::stale_events`]) and returns it; `None` if nothing will ever
    /// happen again.
    pub fn step(&mut self, obs: &mut impl Observer) -> Result<Option<Event>, EdError> {
        loop {
            let Some((slot, time)) = self.queue.first() else {
                return Ok(None);
            };
            if let Some(ev) = self.process(slot, time, obs)? {
                return Ok(Some(ev));
            }
        }
    }

    /// Processes every event earlier than `t` and leaves the engine at
    /// `time() == t`.
    pub fn run_until(&mut self, t: f64, obs: &mut impl Observer) -> Result<(), EdError> {
        if !(t.is_finite() && t >= self.now) {
            return Err(EdError::TargetTime {
                target: t,
                now: self.now,
            });
        }
        while let Some((slot, time)) = self.queue.first() {
            if time >= t {
                break;
            }
            self.process(slot, time, obs)?;
        }
        self.now = t;
        Ok(())
    }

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

    /// Every overlapping disk pair and disk-wall pair at [`Engine::time`],
    /// with its depth. The search bins the current positions afresh, so it
    /// does not rely on the engine's own cell bookkeeping.
    pub fn check(&self) -> Vec<Overlap> {
        let mut out = Vec::new();
        let n = self.props.len();
        let mut lists = Lists::new(self.grid.len(), n);
        let mut pos = vec![Vec2::ZERO; n];
        let mut coords = vec![[0usize; 2]; n];
        for i in (0..n).filter(|&i| self.active[i]) {
            pos[i] = self.grid.wrap(self.state_at(i).0);
            coords[i] = self.grid.coords_of(pos[i]);
            lists.insert(self.grid.index(coords[i]), i);
            let a = self.kin[i].radius;
            for (w, wall) in self.walls.iter().enumerate().filter(|(_, w)| w.active) {
                let depth = a - (wall.normal.dot(pos[i]) - wall.offset);
                if depth > 0.0 {
                    out.push(Overlap {
                        i,
                        partner: Partner::Wall(w),
                        depth,
                        contact: a,
                    });
                }
            }
        }
        for i in (0..n).filter(|&i| self.active[i]) {
            for dy in -1..=1 {
                let Some((cy, sy)) = self.grid.offset(1, coords[i][1], dy) else {
                    continue;
                };
                for dx in -1..=1 {
                    let Some((cx, sx)) = self.grid.offset(0, coords[i][0], dx) else {
                        continue;
                    };
                    let shift = Vec2::new(sx, sy);
                    let mut j = lists.head[self.grid.index([cx, cy])];
                    while j != NONE {
                        let ju = j as usize;
                        if ju > i {
                            let s = self.kin[i].radius + self.kin[ju].radius;
                            let depth = s - (pos[i] - pos[ju] - shift).length();
                            if depth > 0.0 {
                                out.push(Overlap {
                                    i,
                                    partner: Partner::Disk(ju),
                                    depth,
                                    contact: s,
                                });
                            }
                        }
                        j = lists.next[ju];
                    }
                }
            }
        }
        self.check_wall_disks(&pos, &coords, &mut out);
        // Scene ids, the lower first for pairs, in order of the first disk.
        for o in &mut out {
            o.i = self.id(o.i);
            if let Partner::Disk(j) = o.partner {
                let j = self.id(j);
                (o.i, o.partner) = (o.i.min(j), Partner::Disk(o.i.max(j)));
            }
        }
        out.sort_by_key(|o| o.i);
        out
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
    fn slot(&self, id: usize) -> Option<usize> {
        self.slot_of.get(id).map(|&i| i as usize)
    }

    /// The scene index of the engine's disk `i`.
    #[inline]
    fn id(&self, i: usize) -> usize {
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

    /// Removes wall `wall` (e.g. the bottom of the pipe at t = 0), and
    /// with it the wall disks that line it, and re-predicts the disks whose
    /// next event was with either.
    pub fn remove_wall(&mut self, wall: usize) -> Result<(), EdError> {
        let n_walls = self.walls.len();
        let w = self
            .walls
            .get_mut(wall)
            .ok_or(EdError::WallIndex { wall, n_walls })?;
        w.active = false;
        let had_disks = self.wall_disks.disks.iter().any(|d| d.wall == wall);
        if had_disks {
            self.wall_disks.rebuild(&self.grid, &self.walls);
        }
        for i in 0..self.props.len() {
            let with_it = match self.sched[i].pend.what() {
                Pend::Wall(w) => w as usize == wall,
                Pend::WallDisk(k) => self.wall_disks.disks[k as usize].wall == wall,
                _ => false,
            };
            if self.active[i] && with_it {
                self.predict(i)?;
            }
        }
        Ok(())
    }

    /// Replaces the disk-disk material and every wall's material (one per
    /// wall, in scene order), e.g. to switch dissipation on at t = 0.
    /// Trajectories do not change, so nothing is re-predicted.
    pub fn set_materials(&mut self, disk: Material, walls: &[Material]) -> Result<(), EdError> {
        if walls.len() != self.walls.len() {
            return Err(EdError::WallMaterialCount {
                given: walls.len(),
                expected: self.walls.len(),
            });
        }
        crate::error::check_material(|| "disk-disk material".into(), &disk)?;
        for (k, m) in walls.iter().enumerate() {
            crate::error::check_material(|| format!("wall {k}"), m)?;
        }
        self.disk_material = disk;
        for (w, m) in self.walls.iter_mut().zip(walls) {
            w.material = *m;
        }
        Ok(())
    }

    // ---------------------------------------------------------- the loop

    /// Processes the event of `slot` at `time`: `Some` for a real event,
    /// `None` for a stale one. (Inlined into both loops: it is the loop.)
    #[inline(always)]
    fn process(
        &mut self,
        i: usize,
        time: f64,
        obs: &mut impl Observer,
    ) -> Result<Option<Event>, EdError> {
        debug_assert!(time >= self.now, "event at {time} before now {}", self.now);
        self.now = time;
        self.tick_guard()?;
        let pend = self.sched[i].pend;
        if pend.time <= self.sched[i].cross.time {
            match pend.what() {
                Pend::Pair { j, version } => {
                    let j = j as usize;
                    // An exit bumps the version too, so this also rejects
                    // partners that have left.
                    if self.kin[j].version == version {
                        self.collide_pair(i, j, obs)?;
                        return Ok(Some(self.event(i, EventKind::Pair { partner: j })));
                    }
                }
                Pend::Wall(w) => {
                    let w = w as usize;
                    if self.walls[w].active {
                        self.collide_wall(i, w, obs)?;
                        return Ok(Some(self.event(i, EventKind::Wall { wall: w })));
                    }
                }
                Pend::Outflow => {
                    self.exit(i, obs);
                    return Ok(Some(self.event(i, EventKind::Outflow)));
                }
                Pend::WallDisk(k) => {
                    let k = k as usize;
                    let w = self.wall_disks.disks[k].wall;
                    if self.walls[w].active {
                        self.collide_wall_disk(i, k, obs)?;
                        return Ok(Some(self.event(i, EventKind::Wall { wall: w })));
                    }
                }
                Pend::None => {}
            }
            self.stats.stale_events += 1;
            self.predict(i)?;
            Ok(None)
        } else if self.lists {
            self.stats.shell_exits += 1;
            self.rebuild(i)?;
            Ok(Some(self.event(i, EventKind::ShellExit)))
        } else {
            let c = self.sched[i].cross;
            self.cross(i, c)?;
            let axis = if c.axis == 0 { Axis::X } else { Axis::Y };
            Ok(Some(self.event(
                i,
                EventKind::CellCrossing {
                    axis,
                    forward: c.forward,
                },
            )))
        }
    }

    /// The event of the engine's disk `i`, in scene ids.
    fn event(&mut self, i: usize, kind: EventKind) -> Event {
        self.stats.events += 1;
        let kind = match kind {
            EventKind::Pair { partner } => EventKind::Pair {
                partner: self.id(partner),
            },
            k => k,
        };
        Event {
            time: self.now,
            particle: self.id(i),
            kind,
        }
    }

    fn guard_window(&self) -> u64 {
        let k = self.params.collapse_guard.window_events_per_particle;
        ((k * self.n_active as f64).ceil() as u64).max(64)
    }

    #[inline]
    fn tick_guard(&mut self) -> Result<(), EdError> {
        let g = self.params.collapse_guard;
        if !g.enabled {
            return Ok(());
        }
        self.guard.events += 1;
        if self.guard.events < self.guard.window {
            return Ok(());
        }
        let window_s = self.now - self.guard.start;
        let n = self.n_active.max(1);
        let rate_hz = self.guard.events as f64 / (n as f64 * window_s);
        if rate_hz > g.max_event_rate_hz || rate_hz.is_nan() {
            return Err(EdError::InelasticCollapse {
                time: self.now,
                events: self.guard.events,
                n_active: n,
                window_s,
                rate_hz,
                max_rate_hz: g.max_event_rate_hz,
            });
        }
        self.guard = GuardState {
            start: self.now,
            events: 0,
            window: self.guard_window(),
        };
        Ok(())
    }

    // ------------------------------------------------------ state helpers

    /// Position and velocity of `i` at the current time, without storing.
    #[inline]
    fn state_at(&self, i: usize) -> (Vec2, Vec2) {
        self.extrapolate::<true>(&self.kin[i])
    }

    /// Free flight from the particle's own time to now (docs/model.md section
    /// 2); `G = false` skips the gravity terms (only used when `g = 0`).
    #[inline(always)]
    fn extrapolate<const G: bool>(&self, k: &Kin) -> (Vec2, Vec2) {
        fly::<G>(k, self.now, self.g, self.half_g)
    }

    /// The record of `j` without a bounds check, for the neighbour scans.
    ///
    /// # Safety
    ///
    /// `j < kin.len()`: true of every cell member (a disk index) and of
    /// every unused slot (the ghost, the last record); checked in debug
    /// builds.
    #[inline(always)]
    unsafe fn kin_at(&self, j: u32) -> &Kin {
        debug_assert!((j as usize) < self.kin.len(), "member {j} is no record");
        // SAFETY: the caller's precondition.
        unsafe { self.kin.get_unchecked(j as usize) }
    }

    /// Brings `i` up to date (delayed update).
    #[inline]
    fn advance(&mut self, i: usize) {
        let (p, v) = self.state_at(i);
        let k = &mut self.kin[i];
        k.pos = p;
        k.vel = v;
        k.t = self.now;
    }

    fn body(&self, i: usize) -> Body {
        body_of(&self.kin[i], &self.props[i])
    }

    /// Minimum-image separation along periodic axes (positions are wrapped
    /// to within round-off, so one period at most is off).
    #[inline]
    fn min_image(&self, d: Vec2) -> Vec2 {
        min_image(&self.grid, d)
    }

    /// The cell of `i` as (column, row).
    #[inline]
    fn coords(&self, i: usize) -> [usize; 2] {
        self.sched[i].coords.map(|x| x as usize)
    }

    /// Puts `i` last in cell `c`.
    fn cell_insert(&mut self, c: usize, i: usize) -> Result<(), EdError> {
        if !self.cells.insert(c, i as u32) {
            return Err(EdError::CellFull {
                cell: c,
                max: self.cells.members(c).len(),
                particle: self.id(i),
                time: self.now,
            });
        }
        self.kin[i].cell = c as u32;
        Ok(())
    }

    /// Takes `i` out of its cell.
    fn cell_remove(&mut self, i: usize) {
        let found = self.cells.remove(self.kin[i].cell as usize, i as u32);
        debug_assert!(found, "disk {i} missing from its cell {}", self.kin[i].cell);
    }

    /// The TC model's floor on the separation speed from an immobile
    /// partner (flat wall or wall disk), applied after the collision rule:
    /// with `t_c > 0` and a gravity component `g_n = g . n < 0` pressing
    /// the disk into the partner, the normal velocity leaves at least
    /// `v_min = |g_n| t_c`, so the disk comes back `2 v_min / |g_n| = 2 t_c`
    /// later (longer on a convex wall disk), clear of the TC threshold `t_c`
    /// by far more than round-off: a sustained contact becomes bounces of
    /// period `2 t_c`, each one dissipative with Coulomb friction, whose
    /// normal impulses (rule plus lift, `2 m v_min` per period) carry the
    /// weight `m |g_n|` on average (docs/ed.md "Sustained contact with
    /// immobile partners"). Sets the velocity of `i` and returns the extra
    /// impulse on `i` and the kinetic energy it adds,
    /// `m (v_min^2 - v_n^2) / 2 <= m v_min^2 / 2`; `(0, 0)` when nothing
    /// changes (TC off, `g_n >= 0`, or `v_n >= v_min` already).
    fn tc_lift(&mut self, i: usize, normal: Vec2) -> (Vec2, f64) {
        let t_c = self.params.t_c;
        let g_n = self.g.dot(normal);
        if !(t_c > 0.0 && g_n < 0.0) {
            return (Vec2::ZERO, 0.0);
        }
        let v_min = -g_n * t_c;
        let v_n = self.kin[i].vel.dot(normal);
        if v_n >= v_min {
            return (Vec2::ZERO, 0.0);
        }
        let m = self.props[i].mass;
        self.kin[i].vel += (v_min - v_n) * normal;
        (
            m * (v_min - v_n) * normal,
            0.5 * m * (v_min * v_min - v_n * v_n),
        )
    }

    #[inline]
    fn check_finite(&self, i: usize) -> Result<(), EdError> {
        let k = &self.kin[i];
        if k.pos.is_finite() && k.vel.is_finite() && self.props[i].spin.is_finite() {
            Ok(())
        } else {
            Err(EdError::NonFinite {
                what: "state after a collision",
                particle: self.id(i),
                time: self.now,
            })
        }
    }

    // ---------------------------------------------------------- handlers

    fn collide_pair(&mut self, i: usize, j: usize, obs: &mut impl Observer) -> Result<(), EdError> {
        // Both records borrowed once (one range check for the pair): the
        // operations of `advance` and `body` on them.
        let (now, g, half_g, t_c) = (self.now, self.g, self.half_g, self.params.t_c);
        let (Ok([ki, kj]), Ok([pi, pj])) = (
            self.kin.get_disjoint_mut([i, j]),
            self.props.get_disjoint_mut([i, j]),
        ) else {
            // Only a disk named as its own partner (a corrupted
            // checkpoint can say so): the collision along a zero normal
            // would leave NaN velocities, so the same error.
            return Err(EdError::NonFinite {
                what: "state after a collision",
                particle: self.id(i),
                time: self.now,
            });
        };
        for k in [&mut *ki, &mut *kj] {
            (k.pos, k.vel) = fly::<true>(k, now, g, half_g);
            k.t = now;
        }
        let dr = min_image(&self.grid, ki.pos - kj.pos);
        let normal = dr / dr.length();
        let m = tc_material(self.disk_material, t_c, now, [&*pi, &*pj]);
        let o = rules::pair(normal, &body_of(ki, pi), &body_of(kj, pj), &m);
        ki.vel = o.i.vel;
        kj.vel = o.j.vel;
        pi.spin = o.i.spin;
        pj.spin = o.j.spin;
        debug_assert!(
            {
                let s = ki.radius + kj.radius;
                s - dr.length() <= 1e-8 * s
            },
            "pair {i}-{j} overlaps by more than 1e-8 of contact after a collision at t = {now}"
        );
        // `check_finite` of both, and their scene ids, from the borrowed
        // records.
        let finite =
            |k: &Kin, p: &Props| k.pos.is_finite() && k.vel.is_finite() && p.spin.is_finite();
        let ok = [finite(ki, pi), finite(kj, pj)];
        let (a, b) = (ki.id as usize, kj.id as usize);
        let (pos_a, pos_b) = (ki.pos, kj.pos);
        for (k, p) in [(ki, pi), (kj, pj)] {
            k.version = k.version.wrapping_add(1);
            p.collisions += 1;
            p.last = now;
        }
        self.stats.pair_collisions += 1;
        if ok != [true, true] {
            self.check_finite(i)?;
            self.check_finite(j)?;
        }
        // The record names the lower scene index first (the partner got
        // the opposite impulse, and the normal points the other way): the
        // same record whichever of the two held the event, so it does not
        // depend on the engine's own numbering.
        let (first, second, normal, impulse, pos) = if a < b {
            (a, b, normal, o.impulse, pos_a)
        } else {
            (b, a, -normal, -o.impulse, pos_b)
        };
        obs.on_collision(&CollisionRecord {
            time: self.now,
            i: first,
            partner: Partner::Disk(second),
            normal,
            impulse,
            pos: Some(self.grid.wrap(pos)),
            energy_lost: o.energy_lost,
        });
        self.predict(i)?;
        self.predict(j)?;
        self.prefetch_partner();
        Ok(())
    }

    fn collide_wall(&mut self, i: usize, w: usize, obs: &mut impl Observer) -> Result<(), EdError> {
        self.advance(i);
        let normal = self.walls[w].normal;
        debug_assert!(
            {
                let a = self.kin[i].radius;
                let gap = normal.dot(self.kin[i].pos) - self.walls[w].offset - a;
                -gap <= 1e-8 * a
            },
            "disk {i} crosses wall {w} by more than 1e-8 of its radius at a collision at t = {}",
            self.now
        );
        self.collide_immobile(i, w, normal, obs)
    }

    /// Collision of disk `i`, brought up to date, with an immobile partner
    /// of wall `w` (the wall itself or one of its wall disks) along
    /// `normal` (from the partner to the disk): Walton's wall rule with
    /// the wall's material and the TC model, the TC lift, the counters,
    /// the record (as a collision with wall `w`), and `i`'s re-prediction.
    fn collide_immobile(
        &mut self,
        i: usize,
        w: usize,
        normal: Vec2,
        obs: &mut impl Observer,
    ) -> Result<(), EdError> {
        let m = tc_material(
            self.walls[w].material,
            self.params.t_c,
            self.now,
            [&self.props[i]],
        );
        let o = rules::wall(normal, &self.body(i), &m);
        self.kin[i].vel = o.i.vel;
        self.props[i].spin = o.i.spin;
        let (lift, gained) = self.tc_lift(i, normal);
        self.kin[i].version = self.kin[i].version.wrapping_add(1);
        self.props[i].collisions += 1;
        self.props[i].last = self.now;
        self.stats.wall_collisions += 1;
        self.check_finite(i)?;
        obs.on_collision(&CollisionRecord {
            time: self.now,
            i: self.id(i),
            partner: Partner::Wall(w),
            normal,
            impulse: o.impulse + lift,
            pos: Some(self.grid.wrap(self.kin[i].pos)),
            energy_lost: o.energy_lost - gained,
        });
        self.predict(i)
    }

    fn exit(&mut self, i: usize, obs: &mut impl Observer) {
        if self.lists {
            self.unlink(i);
        }
        self.cell_remove(i);
        self.active[i] = false;
        self.kin[i].version = self.kin[i].version.wrapping_add(1);
        self.n_active -= 1;
        self.sched[i].pend = Pending::NONE;
        self.sched[i].cross = Crossing::NONE;
        self.queue.set(i, f64::INFINITY);
        self.stats.exits += 1;
        obs.on_exit(self.id(i), self.now);
    }

    /// A cell crossing: move lists, shift into the new cell's frame, scan
    /// only the newly adjacent cells, keep the best trajectory event.
    fn cross(&mut self, i: usize, c: Crossing) -> Result<(), EdError> {
        self.stats.cell_crossings += 1;
        let a = c.axis as usize;
        let b = 1 - a;
        let old = self.coords(i);
        let Some((k, shift)) = self.grid.step(a, old[a], c.forward) else {
            // Never predicted through an open edge; be defensive anyway.
            return self.predict(i);
        };
        self.kin[i].pos[a] -= shift;
        let mut coords = old;
        coords[a] = k;
        let cell = self.grid.index(coords);
        self.cell_remove(i);
        self.cell_insert(cell, i)?;
        self.sched[i].coords = coords.map(|x| x as u32);

        let (r, v) = self.state_at(i);
        let mut best = Best {
            pend: self.sched[i].pend,
            nan: false,
        };
        let mut pairs = PairScan::new(self.now, best.pend.time);
        let [n_a, n_b] = [self.grid.n[a], self.grid.n[b]];
        let next = if c.forward { k + 1 } else { k.wrapping_sub(1) };
        if next < n_a && coords[b] >= 1 && coords[b] + 1 < n_b && !self.wall_disks.any() {
            // Away from the edges (no wrap, no image shift, the usual
            // case): the newly adjacent cells are three in a line, `next`
            // along `a` and `coords[b] - 1 ..= coords[b] + 1` along `b`, in
            // the order of the general path below.
            let mut cc = [0; 2];
            cc[a] = next;
            cc[b] = coords[b] - 1;
            let first = self.grid.index(cc);
            self.fit_scratch(3);
            let n = if a == 0 {
                // A column: one grid row apart.
                self.cells
                    .gather_block::<3, 1>(first, self.grid.n[0], &mut self.scratch)
            } else {
                self.cells.gather_block::<1, 3>(first, 1, &mut self.scratch)
            };
            let members = &self.scratch[..n];
            if self.has_gravity {
                self.scan::<true, false>(i, r, v, members, Vec2::ZERO, &mut pairs, &mut best);
            } else {
                self.scan::<false, false>(i, r, v, members, Vec2::ZERO, &mut pairs, &mut best);
            }
        } else if let Some((ka, sa)) = self.grid.step(a, k, c.forward) {
            // The newly adjacent row (or column) of up to three cells.
            let mut row = [(0, Vec2::ZERO); 3];
            let mut m = 0;
            for d in [-1, 0, 1] {
                let Some((kb, sb)) = self.grid.offset(b, coords[b], d) else {
                    continue;
                };
                let mut cc = [0; 2];
                cc[a] = ka;
                cc[b] = kb;
                let mut s = Vec2::ZERO;
                s[a] = sa;
                s[b] = sb;
                row[m] = (self.grid.index(cc), s);
                m += 1;
            }
            let row = &row[..m];
            if row.iter().all(|&(_, s)| s == row[0].1) {
                // One image shift (away from periodic corners): gathered.
                self.fit_scratch(row.len());
                let mut cells = [0; 3];
                for (k, &(cell, _)) in row.iter().enumerate() {
                    cells[k] = cell;
                }
                let n = self.cells.gather(&cells[..m], &mut self.scratch);
                let (members, s) = (&self.scratch[..n], row[0].1);
                if self.has_gravity {
                    self.scan::<true, true>(i, r, v, members, s, &mut pairs, &mut best);
                } else {
                    self.scan::<false, true>(i, r, v, members, s, &mut pairs, &mut best);
                }
            } else {
                for &(cell, s) in row {
                    let members = self.cells.members(cell);
                    if self.has_gravity {
                        self.scan::<true, true>(i, r, v, members, s, &mut pairs, &mut best);
                    } else {
                        self.scan::<false, true>(i, r, v, members, s, &mut pairs, &mut best);
                    }
                }
            }
            for &(cell, s) in row {
                if self.wall_disks.any() {
                    let a = self.kin[i].radius;
                    if self.has_gravity {
                        self.scan_wall_disks::<true>(r, v, a, cell, s, &mut best);
                    } else {
                        self.scan_wall_disks::<false>(r, v, a, cell, s, &mut best);
                    }
                }
            }
        }
        self.schedule(i, r, v, &best)
    }

    // ---------------------------------------------------- neighbour lists

    /// A shell exit: `i` leaves its old neighbours' lists, takes its
    /// position now (brought into the periodic cell) as its new shell
    /// centre, moves in the shell-centre grid, builds its new list and is
    /// fully re-predicted over it.
    ///
    /// Like a cell crossing, a rebuild keeps the best trajectory event and
    /// evaluates only the disks new to the list: every pair that stays
    /// listed was scanned by whichever of the two was predicted last. (When
    /// the centre wraps across a periodic boundary the image codes change
    /// and the whole list is scanned.)
    fn rebuild(&mut self, i: usize) -> Result<(), EdError> {
        let mut old = [0u32; OLD_MAX];
        let n_old = self.nb.list(i).len();
        let keep = n_old <= OLD_MAX;
        if keep {
            old[..n_old].copy_from_slice(self.nb.list(i));
        }
        self.unlink(i);
        let shift = self.grid.image_shift(self.state_at(i).0);
        let keep = keep && shift == Vec2::ZERO;
        self.kin[i].pos -= shift;
        let (r, v) = self.state_at(i);
        let c = self.grid.coords_of(r);
        let cell = self.grid.index(c);
        if cell != self.kin[i].cell as usize {
            self.cell_remove(i);
            self.cell_insert(cell, i)?;
        }
        self.nb.centre[i] = r;
        self.sched[i].coords = c.map(|x| x as u32);
        if !keep {
            self.link(i, r, c, 0, None)?;
            return self.predict(i);
        }
        let mut fresh = Fresh {
            old,
            n_old,
            new: [0; OLD_MAX],
            n_new: 0,
            overflow: false,
        };
        self.link(i, r, c, 0, Some(&mut fresh))?;
        if fresh.overflow {
            return self.predict(i);
        }
        let mut best = Best {
            pend: self.sched[i].pend,
            nan: false,
        };
        let entries = &fresh.new[..fresh.n_new];
        let a = self.kin[i].radius;
        if self.has_gravity {
            self.scan_entries::<true>(i, r, v, entries, &mut best);
            self.scan_wall_disks_around::<true>(r, v, a, c, &mut best);
        } else {
            self.scan_entries::<false>(i, r, v, entries, &mut best);
            self.scan_wall_disks_around::<false>(r, v, a, c, &mut best);
        }
        self.schedule(i, r, v, &best)
    }

    /// Adds to `i`'s list (and `i` to theirs) every disk `j >= min_j`,
    /// `j != i`, of the shell-centre grid around cell `c` that meets the
    /// list criterion with `i`'s centre `r`.
    /// With `fresh`, the entries not among `fresh.old` are also collected in
    /// `fresh.new`.
    fn link(
        &mut self,
        i: usize,
        r: Vec2,
        c: [usize; 2],
        min_j: usize,
        mut fresh: Option<&mut Fresh>,
    ) -> Result<(), EdError> {
        let ai = self.kin[i].radius;
        let reach = Vec2::splat(self.nb.reach);
        let (stencil, m) = self.stencil(c);
        for &(cell, s) in &stencil[..m] {
            let code = shift_code(s);
            for &j in self.cells.members(cell) {
                let ju = j as usize;
                let k = &self.kin[ju];
                if ju != i && ju >= min_j {
                    let d = r - (self.nb.centre[ju] + s);
                    let out = (d.abs() - reach).max(Vec2::ZERO);
                    let contact = ai + k.radius;
                    if out.length_squared() < contact * contact {
                        let e = j | code << NB_BITS;
                        if let Some(f) = fresh.as_deref_mut() {
                            f.note(e);
                        }
                        let full = !self.nb.push(i, e)
                            || !self.nb.push(ju, i as u32 | (8 - code) << NB_BITS);
                        if full {
                            return Err(EdError::NeighbourListFull {
                                particle: self.id(i),
                                capacity: self.nb.cap,
                                time: self.now,
                            });
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Takes `i` out of its neighbours' lists and empties its own.
    fn unlink(&mut self, i: usize) {
        let (base, n) = (i * self.nb.lines * 16, self.nb.list(i).len());
        for k in 0..n {
            let j = self.nb.flat()[base + 1 + k] & NB_MASK;
            self.nb.remove_all(j as usize, i as u32);
        }
        self.nb.clear(i);
    }

    /// The 3 x 3 cells around `c` with their image shifts (fewer at open
    /// edges): the array and how many of it are used.
    fn stencil(&self, c: [usize; 2]) -> ([(usize, Vec2); 9], usize) {
        let mut out = [(0, Vec2::ZERO); 9];
        let mut m = 0;
        let cols = [-1, 0, 1].map(|d| self.grid.offset(0, c[0], d));
        for dy in [-1, 0, 1] {
            let Some((cy, sy)) = self.grid.offset(1, c[1], dy) else {
                continue;
            };
            for &(cx, sx) in cols.iter().flatten() {
                out[m] = (self.grid.index([cx, cy]), Vec2::new(sx, sy));
                m += 1;
            }
        }
        (out, m)
    }

    // -------------------------------------------------------- prediction

    /// Full prediction of `i`'s next events from its state now.
    fn predict(&mut self, i: usize) -> Result<(), EdError> {
        match (self.lists, self.has_gravity) {
            (true, true) => self.predict_list::<true>(i),
            (true, false) => self.predict_list::<false>(i),
            (false, true) => self.predict_with::<true>(i),
            (false, false) => self.predict_with::<false>(i),
        }
    }

    /// The earliest wall hit and outflow of `i` (at `r`, `v` now).
    #[inline(always)]
    fn best_trajectory(&self, r: Vec2, v: Vec2, a: f64) -> Best {
        let mut best = Best {
            pend: Pending::NONE,
            nan: false,
        };
        for (w, wall) in self.walls.iter().enumerate() {
            if wall.active {
                let gap = wall.normal.dot(r) - wall.offset - a;
                if let Some(dt) =
                    predict::wall_time(gap, wall.normal.dot(v), wall.normal.dot(self.g))
                {
                    best.consider(self.now + dt, Pend::Wall(w as u32));
                }
            }
        }
        if let Some(level) = self.outflow_y {
            if let Some(dt) = predict::outflow_time(r.y, v.y, self.g.y, level) {
                best.consider(self.now + dt, Pend::Outflow);
            }
        }
        best
    }

    /// Full prediction over the neighbour list ([`Neighbours::List`]).
    #[inline(always)]
    fn predict_list<const G: bool>(&mut self, i: usize) -> Result<(), EdError> {
        let (r, v) = self.extrapolate::<G>(&self.kin[i]);
        let a = self.kin[i].radius;
        let mut best = self.best_trajectory(r, v, a);
        self.scan_entries::<G>(i, r, v, self.nb.list(i), &mut best);
        self.scan_wall_disks_around::<G>(r, v, a, self.coords(i), &mut best);
        self.schedule(i, r, v, &best)
    }

    /// Wall-disk candidates of `i` (at `r`, `v` now, radius `a`) in the
    /// 3 x 3 shell-grid cells around its shell's cell `c`
    /// ([`Neighbours::List`]): the disk stays within `sqrt(2) delta` of its
    /// centre, and the cells are wide enough for that plus the contact
    /// distance, so every wall disk it can touch before its shell exit is
    /// there. Nothing for a scene without wall disks.
    #[inline(always)]
    fn scan_wall_disks_around<const G: bool>(
        &self,
        r: Vec2,
        v: Vec2,
        a: f64,
        c: [usize; 2],
        best: &mut Best,
    ) {
        if !self.wall_disks.any() {
            return;
        }
        let (stencil, m) = self.stencil(c);
        for &(cell, s) in &stencil[..m] {
            self.scan_wall_disks::<G>(r, v, a, cell, s, best);
        }
    }

    /// Pair candidates of `i` (at `r`, `v` now) among neighbour `entries`.
    #[inline(always)]
    fn scan_entries<const G: bool>(
        &self,
        i: usize,
        r: Vec2,
        v: Vec2,
        entries: &[u32],
        best: &mut Best,
    ) {
        let a = self.kin[i].radius;
        let mut pairs = PairScan::new(self.now, best.pend.time);
        for &e in entries {
            let j = e & NB_MASK;
            let s = self.nb.shifts[(e >> NB_BITS) as usize];
            let k = &self.kin[j as usize];
            let (rj, vj) = self.extrapolate::<G>(k);
            if let Some(t) = pairs.time(r - (rj + s), v - vj, a + k.radius) {
                best.pair(&mut pairs, t, j, k.version);
            }
        }
    }

    /// Full prediction over the 3 x 3 cells ([`Neighbours::CellList`]).
    ///
    /// Away from periodic edges the cells' slots are gathered into one
    /// buffer first ([`CellSlots::gather`]), so the scan is one loop over
    /// exactly the members, whatever the cells' occupancies.
    #[inline(always)]
    fn predict_with<const G: bool>(&mut self, i: usize) -> Result<(), EdError> {
        let (r, v) = self.extrapolate::<G>(&self.kin[i]);
        let a = self.kin[i].radius;
        let mut best = self.best_trajectory(r, v, a);
        let mut pairs = PairScan::new(self.now, best.pend.time);
        let c = self.coords(i);
        if let Some((first, stride)) = self.grid.interior_block(c) {
            self.fit_scratch(9);
            let n = self
                .cells
                .gather_block::<3, 3>(first, stride, &mut self.scratch);
            let members = &self.scratch[..n];
            self.scan::<G, false>(i, r, v, members, Vec2::ZERO, &mut pairs, &mut best);
            if self.wall_disks.any() {
                for q in 0..9 {
                    let cell = first + (q / 3) * stride + q % 3;
                    self.scan_wall_disks::<G>(r, v, a, cell, Vec2::ZERO, &mut best);
                }
            }
        } else {
            let (stencil, m) = self.stencil(c);
            for &(cell, s) in &stencil[..m] {
                let members = self.cells.members(cell);
                self.scan::<G, true>(i, r, v, members, s, &mut pairs, &mut best);
                if self.wall_disks.any() {
                    self.scan_wall_disks::<G>(r, v, a, cell, s, &mut best);
                }
            }
        }
        self.schedule(i, r, v, &best)
    }

    /// Makes the gather buffer hold the slots of `cells` cells (it grows
    /// only when the cells' capacity does).
    #[inline(always)]
    fn fit_scratch(&mut self, cells: usize) {
        let need = cells * self.cells.capacity();
        if self.scratch.len() < need {
            self.scratch.resize(need, self.ghost);
        }
    }

    /// Pair candidates of `i` (at `r`, `v` now) among `members`, which
    /// appear shifted by `shift` (periodic images).
    ///
    /// `i` itself may be among them: it has `dr = shift`, `dv = 0`, so
    /// `dr.dv = 0` and the pair test rejects it like any separating pair.
    /// On x86-64 the contact times come two candidates at a time from SSE2
    /// lanes ([`PairScan::times_two`], each `now + pair_time_or_inf` bit
    /// for bit) and the earliest is kept by conditional moves
    /// ([`Earliest`]), in scan order; elsewhere from [`PairScan::time`]
    /// (the same root, the division only where a candidate may win).
    /// `S = false` (only for a zero `shift`) skips adding the shift: the
    /// same bits, see [`PairScan::times_two`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn scan<const G: bool, const S: bool>(
        &self,
        i: usize,
        r: Vec2,
        v: Vec2,
        members: &[u32],
        shift: Vec2,
        pairs: &mut PairScan,
        best: &mut Best,
    ) {
        debug_assert!(
            S || shift == Vec2::ZERO,
            "an unshifted scan with shift {shift:?}"
        );
        let ai = self.kin[i].radius;
        #[cfg(target_arch = "x86_64")]
        {
            // Two candidates at a time (an odd last one twice: the
            // duplicate ties with itself and never changes the best),
            // both times exact, taken in scan order without a branch.
            let mut take = Earliest::new(best);
            let last = members.len().wrapping_sub(1);
            let mut q = 0;
            while q < members.len() {
                // SAFETY: `q < len` (the loop test) and `(q + 1).min(last)`
                // is at most `last = len - 1` (`len > 0` inside the loop).
                // Every cell member is a disk index and every gathered
                // slot a member or the ghost, all below `kin.len()` (the
                // cells' invariant, asserted in debug builds by `kin_at`).
                let (ja, jb, ka, kb) = unsafe {
                    let ja = *members.get_unchecked(q);
                    let jb = *members.get_unchecked((q + 1).min(last));
                    (ja, jb, self.kin_at(ja), self.kin_at(jb))
                };
                let [ta, tb] = pairs.times_two::<G, S>(
                    r,
                    v,
                    ai,
                    shift,
                    (ka.pos, ka.vel, ka.t, ka.radius),
                    (kb.pos, kb.vel, kb.t, kb.radius),
                    self.g,
                    self.half_g,
                );
                take.consider(ta, ja, ka.version);
                take.consider(tb, jb, kb.version);
                q += 2;
            }
            take.store(best);
        }
        #[cfg(not(target_arch = "x86_64"))]
        for &j in members {
            let k = &self.kin[j as usize];
            let (rj, vj) = self.extrapolate::<G>(k);
            if let Some(t) = pairs.time(r - (rj + shift), v - vj, ai + k.radius) {
                best.pair(pairs, t, j, k.version);
            }
        }
    }

    /// Stores the best trajectory event, predicts the next crossing, and
    /// sets the slot to the earlier of the two.
    #[inline(always)]
    fn schedule(&mut self, i: usize, r: Vec2, v: Vec2, best: &Best) -> Result<(), EdError> {
        let ((dx, fx), (dy, fy)) = if self.has_gravity {
            (self.exit_time(i, 0, r, v), self.exit_time(i, 1, r, v))
        } else {
            let ([lo_x, hi_x], [lo_y, hi_y]) = if self.lists {
                (self.exit_bounds(i, 0), self.exit_bounds(i, 1))
            } else {
                // The cell read once for both axes.
                let [cx, cy] = self.sched[i].coords;
                let ((lx, hx), (ly, hy)) = (
                    self.grid.bounds(0, cx as usize),
                    self.grid.bounds(1, cy as usize),
                );
                ([lx, hx], [ly, hy])
            };
            predict::linear_exits(r, v, Vec2::new(lo_x, lo_y), Vec2::new(hi_x, hi_y))
        };
        let (tx, ty) = (self.now + dx, self.now + dy);
        // The earlier axis (x on ties), chosen by selects.
        let use_y = ty < tx;
        let cross = Crossing {
            time: if use_y { ty } else { tx },
            axis: u8::from(use_y),
            forward: if use_y { fy } else { fx },
        };
        let nan = best.nan | tx.is_nan() | ty.is_nan();
        if nan {
            return Err(EdError::NonFinite {
                what: "predicted event time",
                particle: self.id(i),
                time: self.now,
            });
        }
        let sc = &mut self.sched[i];
        sc.pend = best.pend;
        sc.cross = cross;
        self.queue.set_hot(i, best.pend.time.min(cross.time));
        self.prefetch_next();
        Ok(())
    }

    /// The bounds of `i`'s cell (or shell) along axis `a`.
    #[inline(always)]
    fn exit_bounds(&self, i: usize, a: usize) -> [f64; 2] {
        if self.lists {
            let (x, d) = (self.nb.centre[i][a], self.nb.delta);
            [x - d, x + d]
        } else {
            let (lo, hi) = self.grid.bounds(a, self.sched[i].coords[a] as usize);
            [lo, hi]
        }
    }

    /// Time until `i` (at `r`, `v` now, under gravity) leaves its cell (or
    /// shell) along axis `a`, and whether forwards.
    #[inline(always)]
    fn exit_time(&self, i: usize, a: usize, r: Vec2, v: Vec2) -> (f64, bool) {
        let [lo, hi] = self.exit_bounds(i, a);
        if self.g[a] == 0.0 {
            predict::linear_exit_or_inf(r[a], v[a], lo, hi)
        } else {
            predict::interval_exit(r[a], v[a], self.g[a], lo, hi).unwrap_or((f64::INFINITY, false))
        }
    }

    // ---------------------------------------------------------- prefetch

    /// Asks the cache for the records of the particle the queue will most
    /// likely pop next (its root): a pure hint, results do not depend on it.
    /// Called after every reschedule, so after the first of a pair
    /// collision's two predictions the fetch overlaps the second.
    #[inline(always)]
    fn prefetch_next(&self) {
        if let Some(s) = self.queue.peek_hint() {
            if let (Some(sc), Some(k), Some(p)) =
                (self.sched.get(s), self.kin.get(s), self.props.get(s))
            {
                prefetch(sc);
                prefetch(k);
                prefetch(p);
                if self.lists {
                    if let Some(l) = self.nb.data.get(s * self.nb.lines) {
                        prefetch(l);
                    }
                }
            }
        }
    }

    /// The second stage: the partner of the next particle's pair event
    /// (reads the next particle's record, fetched by [`Self::prefetch_next`]).
    #[inline(always)]
    fn prefetch_partner(&self) {
        if let Some(s) = self.queue.peek_hint() {
            if let Some(sc) = self.sched.get(s) {
                if sc.pend.kind == PendKind::Pair {
                    let j = sc.pend.a as usize;
                    if let (Some(k), Some(p)) = (self.kin.get(j), self.props.get(j)) {
                        prefetch(k);
                        prefetch(p);
                    }
                }
                if self.lists {
                    return;
                }
                // The slots of the next particle's 3 x 3 stencil, the
                // middle cell of each row (wrapped rows; at an open edge a
                // wrong row is a wasted hint, nothing more).
                let [nx, ny] = self.grid.n;
                let [cx, cy] = sc.coords.map(|x| x as usize);
                // The rows below and above, wrapped by selects (no
                // division: the coordinates are already inside the grid).
                let below = if cy == 0 { ny - 1 } else { cy - 1 };
                let above = if cy + 1 >= ny { 0 } else { cy + 1 };
                for y in [below, cy, above] {
                    self.cells.prefetch(y * nx + cx);
                }
            }
        }
    }
}

/// Free flight of `k` from its own time to `now` (docs/model.md section 2):
/// position and velocity; `G = false` skips the gravity terms (only used
/// when `g = 0`).
#[inline(always)]
fn fly<const G: bool>(k: &Kin, now: f64, g: Vec2, half_g: Vec2) -> (Vec2, Vec2) {
    let dt = now - k.t;
    if G {
        (k.pos + k.vel * dt + half_g * (dt * dt), k.vel + g * dt)
    } else {
        (k.pos + k.vel * dt, k.vel)
    }
}

/// What the collision rules need of a disk, from its two records.
#[inline(always)]
fn body_of(k: &Kin, p: &Props) -> Body {
    Body {
        vel: k.vel,
        spin: p.spin,
        mass: p.mass,
        radius: k.radius,
    }
}

/// The TC model (docs/model.md section 4): elastic and smooth if any of the
/// colliding disks collided less than `t_c` ago, else `m`.
#[inline(always)]
fn tc_material<const K: usize>(m: Material, t_c: f64, now: f64, disks: [&Props; K]) -> Material {
    if t_c > 0.0 && disks.iter().any(|p| now - p.last < t_c) {
        Material::ELASTIC_SMOOTH
    } else {
        m
    }
}

/// Minimum-image separation along the periodic axes of `grid`
/// (positions are wrapped to within round-off, so one period at most is
/// off).
#[inline]
fn min_image(grid: &Grid, mut d: Vec2) -> Vec2 {
    for a in 0..2 {
        if grid.is_periodic(a) {
            let p = grid.period(a);
            if d[a] > 0.5 * p {
                d[a] -= p;
            } else if d[a] < -0.5 * p {
                d[a] += p;
            }
        }
    }
    d
}

/// Prefetches the cache line holding `r` (x86-64 `prefetcht0`; nothing
/// elsewhere).
#[inline(always)]
fn prefetch<T>(r: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `r` is a valid reference; a prefetch never faults and has no
    // architectural effect.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((r as *const T).cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = r;
}
