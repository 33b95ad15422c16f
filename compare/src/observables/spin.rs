//! Spin order: the correlation of the spins of neighbouring disks.
//!
//! For a set of pairs `P` with weights `c_ij`, the spin correlation is
//!
//! `C = sum_P c_ij w_i w_j / sum_P c_ij (w_i^2 + w_j^2) / 2`,
//!
//! which lies in `[-1, 1]` (since `|w_i w_j| <= (w_i^2 + w_j^2) / 2`): `+1`
//! when neighbours spin alike, `-1` when every pair spins in opposite
//! directions with equal magnitude, as gears do. Two disks rolling on each
//! other without sliding have `a_i w_i = -a_j w_j` (docs/model.md section 3:
//! zero tangential contact velocity), so alternating spin order along lines
//! of stress (docs/model.md section 5) gives negative `C`.
//!
//! Two pair sets are used:
//! - *neighbours*: pairs whose surfaces are closer than `tol (a_i + a_j)`
//!   (default `tol = 0.05`), each with weight 1 ([`neighbour_spin_correlation`]);
//! - *active contacts*: pairs that collided since the previous sample,
//!   weighted by their number of collisions, which singles out the
//!   force-carrying contacts of a hard-disk packing ([`PairCounter`],
//!   [`weighted_spin_correlation`]).

use scene::{CollisionRecord, Partner, Snapshot};
use std::collections::HashMap;

/// Correlation over neighbouring pairs (surface gap below `tol (a_i + a_j)`).
/// `None` if there is no such pair or all their spins are zero.
pub fn neighbour_spin_correlation(snap: &Snapshot, tol: f64) -> Option<f64> {
    let n = snap.len();
    if n < 2 {
        return None;
    }
    let a_max = snap.radius.iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * a_max * (1.0 + tol);
    let key = |k: usize| {
        let p = snap.pos[k];
        ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64)
    };
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for k in 0..n {
        grid.entry(key(k)).or_default().push(k);
    }
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let (cx, cy) = key(i);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(others) = grid.get(&(cx + dx, cy + dy)) else {
                    continue;
                };
                for &j in others {
                    if j <= i {
                        continue;
                    }
                    let contact = snap.radius[i] + snap.radius[j];
                    if (snap.pos[i] - snap.pos[j]).length() < contact * (1.0 + tol) {
                        let (wi, wj) = (snap.spin[i], snap.spin[j]);
                        num += wi * wj;
                        den += 0.5 * (wi * wi + wj * wj);
                    }
                }
            }
        }
    }
    (den > 0.0).then(|| num / den)
}

/// Counts disk-disk collisions per pair between two samples.
#[derive(Debug, Clone, Default)]
pub struct PairCounter {
    counts: HashMap<(usize, usize), u32>,
}

impl PairCounter {
    /// An empty counter.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records a collision (wall collisions are ignored).
    pub fn record(&mut self, rec: &CollisionRecord) {
        if let Partner::Disk(j) = rec.partner {
            let key = (rec.i.min(j), rec.i.max(j));
            *self.counts.entry(key).or_insert(0) += 1;
        }
    }

    /// The pairs seen since the last [`PairCounter::take`], with their
    /// counts, sorted by pair; the counter is emptied.
    pub fn take(&mut self) -> Vec<((usize, usize), u32)> {
        let mut v: Vec<_> = self.counts.drain().collect();
        v.sort_unstable();
        v
    }
}

/// Correlation over weighted pairs of scene ids, using the spins in `snap`
/// (pairs with a disk missing from the snapshot are skipped). `None` if no
/// pair is left or all their spins are zero.
pub fn weighted_spin_correlation(snap: &Snapshot, pairs: &[((usize, usize), u32)]) -> Option<f64> {
    let max_id = snap.id.iter().copied().max()?;
    let mut index = vec![usize::MAX; max_id + 1];
    for (k, &id) in snap.id.iter().enumerate() {
        index[id] = k;
    }
    let spin = |id: usize| {
        index
            .get(id)
            .filter(|&&k| k != usize::MAX)
            .map(|&k| snap.spin[k])
    };
    let (mut num, mut den) = (0.0, 0.0);
    for &((i, j), c) in pairs {
        if let (Some(wi), Some(wj)) = (spin(i), spin(j)) {
            let c = c as f64;
            num += c * wi * wj;
            den += c * 0.5 * (wi * wi + wj * wj);
        }
    }
    (den > 0.0).then(|| num / den)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use scene::Vec2;

    fn chain(spins: &[f64]) -> Snapshot {
        // A horizontal chain of touching disks of radius 0.5 mm.
        let n = spins.len();
        Snapshot {
            time: 0.0,
            id: (0..n).collect(),
            pos: (0..n).map(|k| Vec2::new(k as f64 * 1e-3, 0.0)).collect(),
            vel: vec![Vec2::ZERO; n],
            spin: spins.to_vec(),
            radius: vec![0.5e-3; n],
            mass: vec![1.0; n],
        }
    }

    #[test]
    fn alternating_chain_is_minus_one() {
        let spins: Vec<f64> = (0..20)
            .map(|k| if k % 2 == 0 { 3.0 } else { -3.0 })
            .collect();
        let c = neighbour_spin_correlation(&chain(&spins), 0.05).unwrap();
        assert_relative_eq!(c, -1.0, epsilon = 1e-15);
    }

    #[test]
    fn uniform_chain_is_plus_one_and_mixed_in_between() {
        assert_relative_eq!(
            neighbour_spin_correlation(&chain(&[2.0; 10]), 0.05).unwrap(),
            1.0
        );
        // Pairs (1,-1), (-1,2): num = -1 - 2 = -3, den = 1 + 2.5 = 3.5.
        let c = neighbour_spin_correlation(&chain(&[1.0, -1.0, 2.0]), 0.05).unwrap();
        assert_relative_eq!(c, -3.0 / 3.5, epsilon = 1e-15);
    }

    #[test]
    fn only_neighbours_count() {
        // Two alternating pairs 10 mm apart: the far pairs do not count.
        let mut s = chain(&[1.0, -1.0, 1.0, -1.0]);
        s.pos[2].x += 10e-3;
        s.pos[3].x += 10e-3;
        assert_relative_eq!(neighbour_spin_correlation(&s, 0.05).unwrap(), -1.0);
        // No neighbours at all: no value.
        s.pos[1].x += 5e-3;
        s.pos[3].x += 5e-3;
        assert!(neighbour_spin_correlation(&s, 0.05).is_none());
    }

    #[test]
    fn weighted_pairs_from_collisions() {
        let s = chain(&[1.0, -1.0, 1.0]);
        let mut pc = PairCounter::new();
        let rec = |i, j| CollisionRecord {
            time: 0.0,
            i,
            partner: Partner::Disk(j),
            normal: Vec2::X,
            impulse: Vec2::ZERO,
            pos: None,
            energy_lost: 0.0,
        };
        // Pair (0,1) three times (in both orders), pair (0,2) once, a wall once.
        pc.record(&rec(0, 1));
        pc.record(&rec(1, 0));
        pc.record(&rec(0, 1));
        pc.record(&rec(2, 0));
        pc.record(&CollisionRecord {
            partner: Partner::Wall(0),
            ..rec(1, 0)
        });
        let pairs = pc.take();
        assert_eq!(pairs, vec![((0, 1), 3), ((0, 2), 1)]);
        // (3 * -1 + 1 * 1) / (3 + 1) = -0.5.
        assert_relative_eq!(weighted_spin_correlation(&s, &pairs).unwrap(), -0.5);
        assert!(pc.take().is_empty());
    }
}
