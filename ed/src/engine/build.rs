//! Construction: an [`Engine`] from a scene ([`Engine::new`]) and the
//! assembly both construction and restoration from a checkpoint go
//! through ([`Engine::assemble`], used by `checkpoint.rs`): the ghost
//! record, the queue, the derived gravity terms and the scene-index map
//! are made in one place.
//!
//! Construction resolves the neighbour search ([`Neighbours::Auto`]),
//! sizes the neighbour lists and the cell grid for it, numbers the disks
//! in Morton order of their cells (docs/ed.md "Numbering"), gives each
//! cell Oler's bound of slots (`slots.rs`), files every disk in its cell
//! (and, with lists, links it), and predicts every disk.

use scene::{Material, Scene, Vec2};

use super::list_store::{NbLists, MAX_LIST_CAP, NB_MASK};
use super::slots::{self, CellSlots};
use super::state::{Crossing, Engine, GuardState, Kin, Pending, Props, Sched, Stats, WallState};
use super::wall_disks::{self, WallDisks};
use crate::cells::Grid;
use crate::mem::{huge_vec, huge_with_capacity};
use crate::queue::Queue;
use crate::{EdError, EdParams, Neighbours};

/// What an engine is made of besides its per-disk records: the scene's
/// fixed parts and the search structures, empty of disks.
pub(super) struct Frame {
    pub(super) params: EdParams,
    pub(super) gravity: Vec2,
    pub(super) walls: Vec<WallState>,
    pub(super) wall_disks: WallDisks,
    pub(super) disk_material: Material,
    pub(super) outflow_y: Option<f64>,
    pub(super) grid: Grid,
    /// The cells' members (empty at construction, a checkpoint's when
    /// restoring).
    pub(super) cells: CellSlots,
    /// The neighbour lists, if the engine runs with them.
    pub(super) nb: Option<NbLists>,
    /// Largest radius, m.
    pub(super) a_max: f64,
}

/// The per-disk records, in the engine's order (without the ghost).
pub(super) struct Records {
    pub(super) kin: Vec<Kin>,
    pub(super) props: Vec<Props>,
    pub(super) sched: Vec<Sched>,
    pub(super) active: Vec<bool>,
}

/// Where the run stands: time, counters, collapse guard.
pub(super) struct Clock {
    pub(super) now: f64,
    pub(super) stats: Stats,
    pub(super) n_active: usize,
    pub(super) guard: GuardState,
}

/// The neighbour lists' dimensions for a scene (docs/ed.md "Neighbour
/// search"): whether lists are used, the shell half-width `delta`, the
/// criterion `reach` and the entries per list.
struct ListPlan {
    lists: bool,
    delta: f64,
    reach: f64,
    cap: usize,
    /// Smallest radius (at most `a_max`), m.
    a_min: f64,
}

impl ListPlan {
    fn new(scene: &Scene, params: &EdParams, a_max: f64) -> Result<ListPlan, EdError> {
        let n = scene.disks.len();
        let (lists, delta) = match resolve_neighbours(scene, params.neighbours) {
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
        let reach = 2.0 * delta * (1.0 + 1e-6);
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
        let plan = ListPlan {
            lists,
            delta,
            reach,
            cap,
            a_min,
        };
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
            return Ok(ListPlan {
                lists: false,
                delta: 0.0,
                reach: 0.0,
                ..plan
            });
        }
        Ok(plan)
    }

    /// The cell grid: cells one diameter wide (or a disk and a wall disk)
    /// for the cell list; for shell centres the criterion's range, and a
    /// wall disk's contact distance plus the `sqrt(2) delta` a disk may be
    /// off its centre.
    fn grid(&self, scene: &Scene, a_max: f64) -> Grid {
        let n = scene.disks.len();
        let width = if self.lists {
            (2.0 * a_max + self.reach)
                .max(wall_disks::min_cell(scene) + std::f64::consts::SQRT_2 * 0.5 * self.reach)
                * (1.0 + 1e-9)
        } else {
            wall_disks::min_cell(scene)
        };
        Grid::new(
            scene.domain.min,
            scene.domain.max,
            [scene.periodic.x, scene.periodic.y],
            width,
            4 * n + 4096,
        )
    }

    /// The slots a cell starts with: Oler's bound for the members'
    /// reference points, which are at least a contact distance apart
    /// (less a round-off margin), shell centres up to `2 sqrt(2) delta`
    /// less (see `slots.rs`).
    fn slots(&self, grid: &Grid, n: usize) -> usize {
        let gap = 2.0 * self.a_min * (1.0 - 1e-6) - 2.0 * std::f64::consts::SQRT_2 * self.delta;
        let w = grid.cell_width();
        if n == 0 {
            1
        } else {
            slots::oler_bound(w.x, w.y, gap).min(n)
        }
    }
}

impl Engine {
    /// [`Engine::new`]: see the module docs.
    pub(super) fn build(scene: &Scene, params: EdParams) -> Result<Engine, EdError> {
        params.validate()?;
        scene.validate()?;
        if let (Some(y), true) = (scene.outflow_y, scene.periodic.y) {
            return Err(EdError::OutflowPeriodicY { outflow_y: y });
        }
        let n = scene.disks.len();
        let a_max = scene.max_radius();
        let plan = ListPlan::new(scene, &params, a_max)?;
        let grid = plan.grid(scene, a_max);
        let order = spatial_order(scene, &grid, params.renumber);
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
        let frame = Frame {
            params,
            gravity: scene.gravity,
            wall_disks: WallDisks::new(&scene.wall_disks, &grid, |w| {
                walls.get(w).is_some_and(|x| x.active)
            }),
            walls,
            disk_material: scene.material,
            outflow_y: scene.outflow_y,
            cells: CellSlots::new(grid.len(), plan.slots(&grid, n), n as u32),
            nb: plan
                .lists
                .then(|| NbLists::new(plan.delta, plan.reach, plan.cap, n, &grid)),
            grid,
            a_max,
        };
        let records = Records::of_scene(scene, &frame.grid, &order);
        let clock = Clock {
            now: 0.0,
            stats: Stats::default(),
            n_active: n,
            guard: GuardState {
                start: 0.0,
                events: 0,
                window: 0,
            },
        };
        let mut e = Engine::assemble(frame, records, clock)
            .expect("the spatial order is a permutation of the scene's disks");
        e.guard.window = e.guard_window();
        for i in 0..n {
            if e.lists {
                e.nb.centre[i] = e.kin[i].pos;
            }
            e.cell_insert(e.kin[i].cell as usize, i)?;
        }
        if e.lists {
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

    /// The engine of `frame`, `records` and `clock`, with the ghost record
    /// after the disks' (see [`Kin::GHOST`]), a fresh queue of the
    /// parameters' kind with every slot unset (the caller sets them: by
    /// predicting, or from a checkpoint), and the map from scene indices
    /// to the engine's. `Err(i)` if the scene index of record `i` is out of
    /// range or taken twice (only a damaged checkpoint has that).
    pub(super) fn assemble(
        frame: Frame,
        mut records: Records,
        clock: Clock,
    ) -> Result<Engine, usize> {
        let n = records.props.len();
        let mut slot_of = vec![u32::MAX; n];
        for (i, k) in records.kin.iter().enumerate() {
            match slot_of.get_mut(k.id as usize) {
                Some(s) if *s == u32::MAX => *s = i as u32,
                _ => return Err(i),
            }
        }
        records.kin.push(Kin::GHOST);
        let g = frame.gravity;
        Ok(Engine {
            params: frame.params,
            g,
            half_g: 0.5 * g,
            has_gravity: g != Vec2::ZERO,
            walls: frame.walls,
            wall_disks: frame.wall_disks,
            disk_material: frame.disk_material,
            outflow_y: frame.outflow_y,
            grid: frame.grid,
            cells: frame.cells,
            scratch: Vec::new(),
            ghost: n as u32,
            kin: records.kin,
            lists: frame.nb.is_some(),
            nb: frame.nb.unwrap_or_default(),
            a_max: frame.a_max,
            slot_of,
            props: records.props,
            active: records.active,
            sched: records.sched,
            queue: Queue::new(frame.params.queue, n),
            now: clock.now,
            stats: clock.stats,
            n_active: clock.n_active,
            guard: clock.guard,
        })
    }
}

impl Records {
    /// The scene's disks in the engine's `order`, at time 0: positions
    /// wrapped into the periodic cell, each with its cell, nothing pending.
    fn of_scene(scene: &Scene, grid: &Grid, order: &[u32]) -> Records {
        let n = order.len();
        let mut kin = huge_with_capacity(n + 1);
        let mut props = huge_with_capacity(n);
        let mut sched = huge_vec(
            n,
            Sched {
                pend: Pending::NONE,
                cross: Crossing::NONE,
                coords: [0, 0],
            },
        );
        for (i, &k) in order.iter().enumerate() {
            let d = &scene.disks[k as usize];
            let pos = grid.wrap(d.pos);
            let c = grid.coords_of(pos);
            sched[i].coords = c.map(|x| x as u32);
            kin.push(Kin {
                pos,
                vel: d.vel,
                t: 0.0,
                radius: d.radius(),
                version: 0,
                cell: grid.index(c) as u32,
                id: k,
            });
            props.push(Props {
                mass: d.mass,
                spin: d.spin,
                last: f64::NEG_INFINITY,
                collisions: 0,
            });
        }
        Records {
            kin,
            props,
            sched,
            active: vec![true; n],
        }
    }
}

/// The order in which the engine numbers the scene's disks: by the Morton
/// (Z-order) index of their cells, so that disks near in space sit near in
/// memory (their records share pages and hardware-prefetched lines), ties
/// and everything with `renumber` off in scene order.
pub(super) fn spatial_order(scene: &Scene, grid: &Grid, renumber: bool) -> Vec<u32> {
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
pub(super) fn morton(x: u32, y: u32) -> u64 {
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
pub(super) fn resolve_neighbours(scene: &Scene, n: Neighbours) -> Neighbours {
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
