//! Activity: the number of collisions a particle performed during the last
//! `window` of time (the seed paper's definition, docs/model.md section 5, with
//! a window of 1 ms).
//!
//! A collision between disks `i` and `j` counts once for each of them; a
//! collision with a wall counts once for the disk. The window is the
//! half-open interval `(t - window, t]`, so a collision exactly `window`
//! before the sampling time no longer counts. The counter keeps each
//! particle's collision times in a queue and drops those older than the
//! window whenever it is sampled, so memory stays proportional to the number
//! of collisions in one window.

use scene::{CollisionRecord, Partner};
use std::collections::VecDeque;

/// Collision counts over a trailing window, per particle and in total.
/// Serde serializable, so a run's checkpoint can carry it.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ActivityCounter {
    window: f64,
    per_disk: Vec<VecDeque<f64>>,
    events: VecDeque<f64>,
    total: u64,
}

impl ActivityCounter {
    /// A counter for disks with scene ids `0..n_disks`, with a window of
    /// `window_s` seconds (positive).
    pub fn new(n_disks: usize, window_s: f64) -> Self {
        Self {
            window: window_s,
            per_disk: vec![VecDeque::new(); n_disks],
            events: VecDeque::new(),
            total: 0,
        }
    }

    /// The window length, s.
    pub fn window(&self) -> f64 {
        self.window
    }

    /// Records one collision. Ids beyond the counter's size are ignored.
    pub fn record(&mut self, rec: &CollisionRecord) {
        if let Some(q) = self.per_disk.get_mut(rec.i) {
            q.push_back(rec.time);
        }
        if let Partner::Disk(j) = rec.partner {
            if let Some(q) = self.per_disk.get_mut(j) {
                q.push_back(rec.time);
            }
        }
        self.events.push_back(rec.time);
        self.total += 1;
    }

    /// Number of collisions recorded since the start.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Drops what is older than the window ending at `t`.
    fn prune(&mut self, t: f64) {
        let cut = t - self.window;
        for q in &mut self.per_disk {
            while q.front().is_some_and(|&s| s <= cut) {
                q.pop_front();
            }
        }
        while self.events.front().is_some_and(|&s| s <= cut) {
            self.events.pop_front();
        }
    }

    /// Activity of every disk (indexed by scene id) in the window
    /// `(t - window, t]`. Sampling times must not decrease.
    pub fn activity(&mut self, t: f64) -> Vec<u32> {
        self.prune(t);
        let cut = t - self.window;
        self.per_disk
            .iter()
            .map(|q| q.iter().filter(|&&s| s > cut && s <= t).count() as u32)
            .collect()
    }

    /// Number of collisions (events, each pair collision once) in the
    /// window `(t - window, t]`.
    pub fn events_in_window(&mut self, t: f64) -> u64 {
        self.prune(t);
        let cut = t - self.window;
        self.events.iter().filter(|&&s| s > cut && s <= t).count() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::Vec2;

    fn rec(time: f64, i: usize, partner: Partner) -> CollisionRecord {
        CollisionRecord {
            time,
            i,
            partner,
            normal: Vec2::Y,
            impulse: Vec2::ZERO,
            pos: None,
            energy_lost: 0.0,
        }
    }

    #[test]
    fn counts_both_partners_and_walls_once() {
        let mut a = ActivityCounter::new(3, 1e-3);
        a.record(&rec(0.1e-3, 0, Partner::Disk(1)));
        a.record(&rec(0.2e-3, 2, Partner::Wall(0)));
        a.record(&rec(0.3e-3, 1, Partner::Disk(2)));
        assert_eq!(a.activity(0.5e-3), vec![1, 2, 2]);
        assert_eq!(a.events_in_window(0.5e-3), 3);
        assert_eq!(a.total(), 3);
    }

    #[test]
    fn window_is_half_open_and_slides() {
        let mut a = ActivityCounter::new(1, 1e-3);
        for k in 0..10 {
            // One wall collision every 0.25 ms, at 0, 0.25, ..., 2.25 ms.
            a.record(&rec(k as f64 * 0.25e-3, 0, Partner::Wall(0)));
        }
        // (1.0, 2.0] ms holds 1.25, 1.5, 1.75, 2.0: four collisions; the one
        // at exactly 1.0 ms is out. Sampled at 2 ms, the 2.25 ms collision
        // (recorded already) is in the future and does not count.
        assert_eq!(a.activity(2.0e-3), vec![4]);
        // (1.5, 2.5] holds 1.75, 2.0, 2.25.
        assert_eq!(a.activity(2.5e-3), vec![3]);
        assert_eq!(a.events_in_window(2.5e-3), 3);
        // Much later: nothing left.
        assert_eq!(a.activity(10e-3), vec![0]);
    }

    #[test]
    fn ids_out_of_range_are_ignored() {
        let mut a = ActivityCounter::new(1, 1e-3);
        a.record(&rec(0.0, 5, Partner::Disk(0)));
        assert_eq!(a.activity(0.0), vec![1]);
    }
}
