//! Engine configuration: [`EdParams`] and its parts.
//!
//! A plain struct with `Default`, read with serde (`deny_unknown_fields`);
//! every field documents its meaning, unit and default.

use serde::{Deserialize, Serialize};

use crate::EdError;

/// Which event-queue implementation orders the events (see `docs/ed.md`).
/// Both give the identical event sequence: the order is total (time, then
/// particle index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QueueKind {
    /// `std::collections::BinaryHeap` with lazy deletion: the reference.
    BinaryHeap,
    /// A complete 4-ary (tournament) tree over particles, one pending event
    /// per particle, `O(log N)` update without allocation. The default: the
    /// fastest of the three for the benchmarked gas (docs/performance.md).
    #[default]
    Tournament,
    /// A calendar (bucket) queue, Paul 2007 / Smallenburg 2022: `O(1)`
    /// amortised.
    Calendar,
}

/// How the engine finds the disks a disk may hit (see `docs/ed.md`).
///
/// All give the same physics; the event sequences differ only in the
/// bookkeeping events (cell crossings against shell exits) and, through the
/// order of candidates, in which of two exactly simultaneous contacts is
/// taken first.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Neighbours {
    /// A cell list: cells at least one largest diameter wide, a full
    /// prediction scans the 3 x 3 cells around the disk, a disk changes
    /// cell at a cell-crossing event.
    CellList,
    /// Neighbour lists with a shell (Smallenburg 2022): each disk keeps the
    /// list of the disks it can reach while both stay within a square
    /// shell of half-width `shell` times the largest diameter around their
    /// last rebuild positions; a disk leaving its shell rebuilds its list
    /// (a shell-exit event). A full prediction scans only the list.
    List {
        /// Shell half-width in largest diameters, in `(0, 1]`.
        shell: f64,
    },
    /// The faster of the two for the scene, chosen when the engine is
    /// built from the packing fraction of the disks' bounding box (the
    /// period along periodic axes): neighbour lists with a shell of
    /// [`Neighbours::DEFAULT_SHELL`] from [`Neighbours::AUTO_PHI`] on (dense
    /// packings, where a disk moves far less than a diameter between
    /// collisions), the cell list below (docs/performance.md has the
    /// measurements). The default.
    #[default]
    Auto,
}

impl Neighbours {
    /// The shell of [`Neighbours::Auto`]'s lists (largest diameters): the
    /// fastest of the measured values for the pipe (docs/performance.md).
    pub const DEFAULT_SHELL: f64 = 0.2;
    /// The packing fraction from which [`Neighbours::Auto`] takes lists:
    /// above the gases at 0.5 and 0.7 (the cell list faster in CPU time by
    /// about 20 % and 12 %) and below the pipe's pile at rest (about 0.8;
    /// lists faster by 30 %), docs/performance.md.
    pub const AUTO_PHI: f64 = 0.75;
}

/// The collapse guard: stops a run whose event rate runs away (inelastic
/// collapse, docs/model.md section 4) instead of letting it hang.
///
/// The run is cut into windows of `window_events_per_particle * N_active`
/// events (at least 64); at the end of each window the mean rate
/// `events / (N_active * window duration)` must not exceed
/// `max_event_rate_hz`, else the run stops with
/// [`EdError::InelasticCollapse`]. Events are everything the loop pops:
/// collisions, cell crossings, stale events, exits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollapseGuard {
    /// Whether the guard is on. Default `true`.
    pub enabled: bool,
    /// Window length, in events per active particle. Default 50.
    pub window_events_per_particle: f64,
    /// Ceiling on the mean event rate over a window, in events per active
    /// particle per second of simulated time (Hz). Default `1e9`: three
    /// orders of magnitude above the most active particles of the seed
    /// paper's pipe (about `3e5` collisions per particle per second), and
    /// far above any rate in reduced units; a collapsing cluster drives the
    /// rate to infinity, so it crosses any finite ceiling.
    pub max_event_rate_hz: f64,
}

impl Default for CollapseGuard {
    fn default() -> Self {
        Self {
            enabled: true,
            window_events_per_particle: 50.0,
            max_event_rate_hz: 1e9,
        }
    }
}

/// Parameters of the event-driven engine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EdParams {
    /// Contact duration of the TC model, s (docs/model.md section 4): a
    /// collision is elastic and smooth when either partner collided less
    /// than `t_c` ago (for walls: when the disk did). `0` switches the TC
    /// model off. Default `0`.
    pub t_c: f64,
    /// The event queue implementation. Default [`QueueKind::Tournament`].
    pub queue: QueueKind,
    /// The collapse guard. Default: on, see [`CollapseGuard::default`].
    pub collapse_guard: CollapseGuard,
    /// The neighbour search. Default [`Neighbours::Auto`].
    pub neighbours: Neighbours,
    /// Number the disks inside the engine in spatial (Morton) order of
    /// their cells at build time, so that neighbours sit near in memory
    /// (docs/performance.md: faster at large N). The API speaks scene
    /// indices either way; the event sequence differs only in the order
    /// of exactly simultaneous events. Default `true`.
    pub renumber: bool,
}

impl Default for EdParams {
    fn default() -> Self {
        Self {
            t_c: 0.0,
            queue: QueueKind::default(),
            collapse_guard: CollapseGuard::default(),
            neighbours: Neighbours::default(),
            renumber: true,
        }
    }
}

impl EdParams {
    /// Checks every range; the engine calls this when it is built.
    pub fn validate(&self) -> Result<(), EdError> {
        let bad = |param, value, expected| EdError::Param {
            param,
            value,
            expected,
        };
        if !(self.t_c >= 0.0 && self.t_c.is_finite()) {
            return Err(bad("t_c", self.t_c, "a finite t_c >= 0 s"));
        }
        if let Neighbours::List { shell } = self.neighbours {
            if !(shell > 0.0 && shell <= 1.0) {
                return Err(bad(
                    "neighbours.list.shell",
                    shell,
                    "a shell half-width in (0, 1] largest diameters",
                ));
            }
        }
        let g = &self.collapse_guard;
        if !(g.window_events_per_particle > 0.0 && g.window_events_per_particle.is_finite()) {
            return Err(bad(
                "collapse_guard.window_events_per_particle",
                g.window_events_per_particle,
                "a finite number > 0",
            ));
        }
        if g.max_event_rate_hz <= 0.0 || g.max_event_rate_hz.is_nan() {
            return Err(bad(
                "collapse_guard.max_event_rate_hz",
                g.max_event_rate_hz,
                "a rate > 0 Hz",
            ));
        }
        Ok(())
    }
}
