//! What the engines report: per-contact summaries and collision records when
//! a contact ends, exits through the outflow, the current contact forces, and
//! counters.

use scene::{CollisionRecord, Partner, Vec2};

/// A completed contact, in full. The spring-dashpot mode measures times by
/// interpolating the overlap's sign change inside the step; the rapier-native
/// mode by whole steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSummary {
    /// Scene index of the first disk.
    pub i: usize,
    /// The other party.
    pub partner: Partner,
    /// When the overlap began, s.
    pub t_start: f64,
    /// When the overlap ended, s.
    pub t_end: f64,
    /// Unit normal from the partner towards disk `i` when the contact began.
    pub normal_start: Vec2,
    /// The contact force on disk `i` integrated over the contact, kg m/s.
    pub impulse: Vec2,
    /// Energy taken from the disks' motion by the contact, J. Spring-dashpot
    /// mode: the sum over the contact's kicks of impulse times mean velocity,
    /// which is exactly the kinetic energy the integrator removed (a
    /// round-off below zero for an elastic contact). Rapier-native mode: the
    /// drop of the pair's kinetic plus potential energy over the contact.
    pub energy_lost: f64,
    /// Largest overlap during the contact, m.
    pub max_overlap: f64,
    /// Number of time steps during which the contact was active.
    pub steps: u64,
}

impl ContactSummary {
    /// Contact duration, s.
    pub fn duration(&self) -> f64 {
        self.t_end - self.t_start
    }

    /// The engine-independent record: `time` is the contact's start, `normal`
    /// its normal at the start, `impulse` the integrated force, no position
    /// and `energy_lost` the dissipated energy clamped at zero.
    pub fn record(&self) -> CollisionRecord {
        CollisionRecord {
            time: self.t_start,
            i: self.i,
            partner: self.partner,
            normal: self.normal_start,
            impulse: self.impulse,
            pos: None,
            energy_lost: self.energy_lost.max(0.0),
        }
    }
}

/// Callbacks of a running engine; every method has a no-op default and `()`
/// implements the trait.
///
/// A DEM contact is reported when it ENDS (so records arrive ordered by end
/// time, not by their `time`, which is the contact's start).
pub trait Observer {
    /// A contact ended; `rec.time` is when it began (see
    /// [`ContactSummary::record`]).
    fn on_collision(&mut self, _rec: &CollisionRecord) {}
    /// A contact ended, with its full summary. Called right after
    /// [`Observer::on_collision`] for the same contact.
    fn on_contact(&mut self, _summary: &ContactSummary) {}
    /// Disk `id` fell below the scene's outflow level at `time` (s) and left.
    fn on_exit(&mut self, _id: usize, _time: f64) {}
}

impl Observer for () {}

/// One current contact, for observables and the contact virial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Scene index of the first disk.
    pub i: usize,
    /// The other party.
    pub partner: Partner,
    /// Unit normal from the partner towards disk `i`.
    pub normal: Vec2,
    /// Overlap, m.
    pub overlap: f64,
    /// Force on disk `i` (the partner feels its opposite), N.
    pub force: Vec2,
    /// Branch vector for the contact virial: from the partner's centre to
    /// disk `i`'s centre (minimum image) for a disk pair; from the contact
    /// point on the wall to disk `i`'s centre for a wall. m.
    pub branch: Vec2,
    /// Centre of disk `i` (wrapped into the periodic cell), m.
    pub pos: Vec2,
}

/// Counters of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Time steps taken.
    pub steps: u64,
    /// Contacts that began.
    pub contacts_begun: u64,
    /// Contacts that ended (and were reported).
    pub contacts_ended: u64,
    /// Disks that left through the outflow.
    pub exits: u64,
    /// Runs of rapier's collision detection.
    pub detections: u64,
    /// Pairs rapier's broad phase handed to its narrow phase at the last
    /// detection (spring-dashpot mode; 0 in the rapier-native mode). O(N)
    /// for any packing; see docs/dem.md, "Contact detection".
    pub broad_phase_pairs: u64,
}
