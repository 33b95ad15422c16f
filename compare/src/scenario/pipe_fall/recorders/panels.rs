//! The Fig. 1 panels: at each panel time the disks with their activity
//! (`snapshots.csv`), the panel's statistics ([`PanelStats`], the
//! summary's per-panel fields) and the snapshot kept for the end, when
//! they make `fig1.png`.

use super::{End, Measured, Recorder, Sample};
use crate::error::CompareError;
use crate::output::num;
use crate::scenario::pipe_fall::figures;
use crate::scenario::pipe_fall::outputs::Tables;
use crate::scenario::pipe_fall::summary::{PanelStats, PipeFallResult};
use scene::Snapshot;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default)]
pub struct PanelRecorder {
    /// The statistics of the panels taken so far.
    pub stats: Vec<PanelStats>,
    /// Their disks and the activity of every disk, by scene index.
    pub panels: Vec<(SavedSnapshot, Vec<u32>)>,
}

impl Recorder for PanelRecorder {
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError> {
        if !s.setup.is_panel_time(s.tm) {
            return Ok(());
        }
        let (snap, act) = (s.snap, s.activity);
        for k in 0..snap.len() {
            tables.snapshots.row([
                num(s.tm),
                snap.id[k].to_string(),
                num(snap.pos[k].x * 1e3),
                num(snap.pos[k].y * 1e3),
                num(snap.vel[k].x),
                num(snap.vel[k].y),
                num(snap.spin[k]),
                num(snap.radius[k] * 1e3),
                act[snap.id[k]].to_string(),
            ])?;
        }
        let present: Vec<u32> = snap.id.iter().map(|&i| act[i]).collect();
        self.stats.push(PanelStats {
            t_ms: s.tm,
            activity_mean: m.activity_mean,
            activity_median: median(&present),
            collisions_window: s.window_events,
            e_diss: s.events.dissipated,
            lag_mm: m.lag_mm,
            vy_wall: m.vy_wall,
            vy_centre: m.vy_centre,
            phi_core: m.phi_core,
            cracks: m.cracks,
            spin_neighbour: m.spin_neighbour,
            spin_active: m.spin_active,
        });
        self.panels.push((snap.into(), act.to_vec()));
        Ok(())
    }

    fn finish(&self, end: &End<'_>, result: &mut PipeFallResult) -> Result<(), CompareError> {
        result.panels = self.stats.clone();
        let panels: Vec<(Snapshot, &[u32])> = self
            .panels
            .iter()
            .map(|(s, a)| (s.into(), a.as_slice()))
            .collect();
        figures::write_fig1(
            &panels,
            end.p,
            &end.setup.pipe,
            end.setup.d0,
            &end.out.join("fig1.png"),
        )
    }
}

/// Median of counts (mean of the two middle ones for an even count; NaN
/// for none).
fn median(v: &[u32]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_unstable();
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2] as f64
    } else {
        0.5 * (s[n / 2 - 1] as f64 + s[n / 2] as f64)
    }
}

/// A [`Snapshot`] in a serializable form (a Fig. 1 panel kept for the end).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SavedSnapshot {
    time: f64,
    id: Vec<usize>,
    pos: Vec<[f64; 2]>,
    vel: Vec<[f64; 2]>,
    spin: Vec<f64>,
    radius: Vec<f64>,
    mass: Vec<f64>,
}

impl From<&Snapshot> for SavedSnapshot {
    fn from(s: &Snapshot) -> Self {
        Self {
            time: s.time,
            id: s.id.clone(),
            pos: s.pos.iter().map(|v| [v.x, v.y]).collect(),
            vel: s.vel.iter().map(|v| [v.x, v.y]).collect(),
            spin: s.spin.clone(),
            radius: s.radius.clone(),
            mass: s.mass.clone(),
        }
    }
}

impl From<&SavedSnapshot> for Snapshot {
    fn from(s: &SavedSnapshot) -> Self {
        let v = |a: &[[f64; 2]]| a.iter().map(|q| scene::Vec2::new(q[0], q[1])).collect();
        Self {
            time: s.time,
            id: s.id.clone(),
            pos: v(&s.pos),
            vel: v(&s.vel),
            spin: s.spin.clone(),
            radius: s.radius.clone(),
            mass: s.mass.clone(),
        }
    }
}
