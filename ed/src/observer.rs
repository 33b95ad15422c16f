//! Observer hooks: the engine offers every collision and every exit to an
//! [`Observer`] and knows no particular observable (rapier's habit: a small
//! trait that `()` implements as a no-op).

use scene::CollisionRecord;

/// Receives what the engine does. Every method has a no-op default.
pub trait Observer {
    /// A pair or wall collision has just been applied.
    fn on_collision(&mut self, rec: &CollisionRecord) {
        let _ = rec;
    }

    /// Disk `id` fell below the outflow level at `time` (s) and left.
    fn on_exit(&mut self, id: usize, time: f64) {
        let _ = (id, time);
    }
}

impl Observer for () {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        (**self).on_collision(rec)
    }

    fn on_exit(&mut self, id: usize, time: f64) {
        (**self).on_exit(id, time)
    }
}

/// An observer that keeps every collision record and exit (tests, small runs).
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// Every collision, in order.
    pub collisions: Vec<CollisionRecord>,
    /// Every exit `(id, time)`, in order.
    pub exits: Vec<(usize, f64)>,
}

impl Observer for Recorder {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collisions.push(*rec);
    }

    fn on_exit(&mut self, id: usize, time: f64) {
        self.exits.push((id, time));
    }
}
