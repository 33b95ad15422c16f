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
//!
//! The engine in rooms, by role (each module's header says more):
//!
//! | module | role |
//! |--------|------|
//! | `state` | the [`Engine`]'s fields and the per-particle records |
//! | `build` | construction, and the assembly a checkpoint's restoration shares |
//! | this file | the public step loop: pop, validate, dispatch |
//! | `collide` | the collision handlers (pair, wall, wall disk, exit) |
//! | `prediction` | full predictions, crossing times, scheduling |
//! | `scan` | the tuned neighbour scan: SSE2 lanes and assembly selects |
//! | `frame` | free flight, cell frames, minimum image, the 3 x 3 stencil |
//! | `crossing` | cell crossings |
//! | `lists`, `list_store` | neighbour lists: the shell exit, and their storage |
//! | `slots`, `wall_disks` | the cells' members; the rough walls' fixed disks |
//! | `check` | overlaps, finiteness, the collapse guard |
//! | `access`, `control`, `rescale` | reading the state; changing walls, materials, velocities |
//! | `checkpoint` | exact checkpoints and their byte format |
//! | `prefetch` | the cache hint |
//!
//! On x86-64 the scan uses SSE2 and a few lines of inline assembly; the
//! `portable` feature (and any other target) compiles the portable code
//! instead, which gives the same bits (`tests/checkpoint_golden.rs`).

use scene::Scene;

mod access;
mod build;
mod check;
mod checkpoint;
mod collide;
mod control;
mod crossing;
mod frame;
mod list_store;
mod lists;
mod prediction;
mod prefetch;
mod rescale;
mod scan;
mod slots;
mod state;
mod wall_disks;

pub use checkpoint::Checkpoint;
pub use state::{Engine, Overlap, Stats};

use crate::queue::EventQueue;
use crate::{Axis, EdError, EdParams, Event, EventKind, Observer};
use state::Pend;

impl Engine {
    /// Builds an engine from a scene (validated first) at time 0.
    pub fn new(scene: &Scene, params: EdParams) -> Result<Engine, EdError> {
        Engine::build(scene, params)
    }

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
}
