//! The neighbour scan, the engine's hottest code (docs/performance.md
//! "Per-event cost"): the pair candidates among gathered cell members, two
//! at a time in SSE2 lanes ([`crate::predict::PairScan::times_two`]) with
//! the earliest kept by conditional moves written in assembly
//! ([`Earliest`]); the candidates of a neighbour list; the wall disks of a
//! cell. Everything x86-64 here has a portable twin that gives the same
//! bits (the `portable` feature forces it; `tests/checkpoint_golden.rs`).
//! The scan order decides exact ties (docs/ed.md "Checkpoints").

use scene::Vec2;

use super::list_store::{NB_BITS, NB_MASK};
use super::state::{Engine, Pend, PendKind, Pending};
use crate::predict::{self, PairScan};

/// The earliest pair candidate of a scan, kept in registers and updated
/// with conditional moves: whether a candidate is the earliest so far is
/// close to a coin flip, so a branch would be mispredicted often.
#[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
pub(super) struct Earliest {
    pub(super) time: f64,
    pub(super) j: u32,
    pub(super) version: u32,
    /// The best time before the scan: a candidate was taken iff `time`
    /// is now below it (each one taken is strictly earlier).
    pub(super) start: f64,
    pub(super) nan: bool,
}

#[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
impl Earliest {
    #[inline(always)]
    pub(super) fn new(best: &Best) -> Self {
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
    pub(super) fn consider(&mut self, t: f64, j: u32, version: u32) {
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
    pub(super) fn store(&self, best: &mut Best) {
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
pub(super) struct Best {
    pub(super) pend: Pending,
    pub(super) nan: bool,
}

impl Best {
    /// A search that starts from `pend` (a crossing or a rebuild keeps the
    /// best trajectory event found before).
    #[inline(always)]
    pub(super) fn keeping(pend: Pending) -> Best {
        Best { pend, nan: false }
    }

    /// A pair candidate `j` (collision counter `version`) that passed the
    /// scan's pre-test, with its contact time `t`: taken if it is earlier.
    #[inline(always)]
    pub(super) fn pair(&mut self, scan: &mut PairScan, t: f64, j: u32, version: u32) {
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
    pub(super) fn consider(&mut self, time: f64, what: Pend) {
        if time < self.pend.time {
            self.pend = Pending::new(time, what);
        } else if time.is_nan() {
            self.nan = true;
        }
    }
}

impl Engine {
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
    pub(super) fn scan<const G: bool, const S: bool>(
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
        #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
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
        #[cfg(not(all(target_arch = "x86_64", not(feature = "portable"))))]
        for &j in members {
            let k = &self.kin[j as usize];
            let (rj, vj) = self.extrapolate::<G>(k);
            if let Some(t) = pairs.time(r - (rj + shift), v - vj, ai + k.radius) {
                best.pair(pairs, t, j, k.version);
            }
        }
    }

    /// Pair candidates of `i` (at `r`, `v` now) among neighbour `entries`.
    #[inline(always)]
    pub(super) fn scan_entries<const G: bool>(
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

    /// Wall-disk candidates of `i` (at `r`, `v` now, radius `a`) in the
    /// 3 x 3 shell-grid cells around its shell's cell `c`
    /// ([`crate::Neighbours::List`]): the disk stays within `sqrt(2) delta` of its
    /// centre, and the cells are wide enough for that plus the contact
    /// distance, so every wall disk it can touch before its shell exit is
    /// there. Nothing for a scene without wall disks.
    #[inline(always)]
    pub(super) fn scan_wall_disks_around<const G: bool>(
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

    /// Makes the gather buffer hold the slots of `cells` cells (it grows
    /// only when the cells' capacity does).
    #[inline(always)]
    pub(super) fn fit_scratch(&mut self, cells: usize) {
        let need = cells * self.cells.capacity();
        if self.scratch.len() < need {
            self.scratch.resize(need, self.ghost);
        }
    }

    /// Wall-disk candidates of `i` (at `r`, `v` now, radius `a`) in cell
    /// `cell`, whose members appear shifted by `shift`.
    #[inline]
    pub(super) fn scan_wall_disks<const G: bool>(
        &self,
        r: Vec2,
        v: Vec2,
        a: f64,
        cell: usize,
        shift: Vec2,
        best: &mut Best,
    ) {
        for &k in self.wall_disks.in_cell(cell) {
            let wd = &self.wall_disks.disks[k as usize];
            let d = r - (wd.pos + shift);
            let s = a + wd.radius();
            let horizon = best.pend.time - self.now;
            let dt = if G {
                predict::fixed_disk_time_within(d, v, self.g, s, horizon)
            } else {
                predict::pair_time_within(d, v, s, horizon)
            };
            if let Some(dt) = dt {
                best.consider(self.now + dt, Pend::WallDisk(k));
            }
        }
    }
}
