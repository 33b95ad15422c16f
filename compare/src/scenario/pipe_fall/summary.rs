//! What a pipe-fall run reports ([`PipeFallResult`]) and its summary: the
//! deterministic fields of `summary.csv` and the sweep tables, and the
//! lines for people. The run fills the run-wide values, each recorder its
//! observable's ([`super::recorders::Recorder::finish`]).

use super::params::{self, PipeFallParams};
use super::prep::PrepReport;
use crate::observables::velocity::ShearLine;
use crate::output::num;
use crate::scenario::Summary;
use serde::{Deserialize, Serialize};

/// The result of a pipe-fall run.
#[derive(Debug, Clone, PartialEq)]
pub struct PipeFallResult {
    /// The parameters of the run.
    pub params: PipeFallParams,
    /// Packing fraction of the initial bulk (without top and bottom layers).
    pub phi_bulk: Option<f64>,
    /// Packing fraction of the whole initial pile.
    pub phi_whole: f64,
    /// Events the engine processed (collisions, cell crossings, ...).
    pub events: u64,
    /// Collisions.
    pub collisions: u64,
    /// Wall time of the simulation and its sampling, s.
    pub wall_s: f64,
    /// Largest `|E_kin + E_pot + E_diss - E(0)| / |E(0)|` over the samples
    /// (NaN once a disk has left).
    pub max_balance_rel: f64,
    /// Largest `|E_kin + E_pot + E_diss - E(0)|` over the samples, J/m.
    pub max_balance_abs: f64,
    /// Energy dissipated by the end, J/m.
    pub e_diss: f64,
    /// Kinetic energy at the start, J/m.
    pub e_kin0: f64,
    /// Disks that left through the outflow.
    pub exits: usize,
    /// Largest overlap found by the engine's check at the samples, relative
    /// to the contact distance (0 if none).
    pub max_overlap_rel: f64,
    /// The observables at each Fig. 1 panel time (the last is `t_end`).
    pub panels: Vec<PanelStats>,
    /// Crack tracks found: count.
    pub cracks: usize,
    /// Crack tracks that lived at least 1 ms.
    pub cracks_1ms: usize,
    /// The widest crack: (position at first sighting mm, max width mm,
    /// first sighting ms, lifetime ms).
    pub widest_crack: Option<(f64, f64, f64, f64)>,
    /// Shear lines at the left and right wall of the time-averaged velocity
    /// profile.
    pub shear: [Option<ShearLine>; 2],
    /// What the dynamic preparation reported (`None` for the geometric
    /// one).
    pub prep: Option<PrepReport>,
    /// The contrast measures' summary fields and line.
    pub contrast: (Vec<(String, String)>, String),
}

/// The observables at one Fig. 1 panel time: the values the summary
/// reports and the `t_c` study compares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PanelStats {
    /// Time, ms.
    pub t_ms: f64,
    /// Mean activity per disk.
    pub activity_mean: f64,
    /// Median activity of the disks.
    pub activity_median: f64,
    /// Collisions in the activity window.
    pub collisions_window: u64,
    /// Energy dissipated so far, J/m.
    pub e_diss: f64,
    /// Centre of mass height minus that of free fall, mm (positive: the
    /// pile lags behind free fall).
    pub lag_mm: f64,
    /// Mean v_y of the wall layer, m/s.
    pub vy_wall: f64,
    /// Mean v_y of the centre layer, m/s.
    pub vy_centre: f64,
    /// Packing fraction of the pile's core (10th to 90th height percentile).
    pub phi_core: f64,
    /// Cracks present.
    pub cracks: usize,
    /// Spin correlation of neighbours.
    pub spin_neighbour: Option<f64>,
    /// Spin correlation of active contacts.
    pub spin_active: Option<f64>,
}

/// A number, or `NaN` for none.
pub fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "NaN".to_string(), num)
}

impl PanelStats {
    /// The summary fields of the panel, named with its time.
    fn fields(&self) -> [(String, String); 11] {
        let t = (self.t_ms * 1e6).round() / 1e6;
        [
            (format!("activity_{t}ms"), num(self.activity_mean)),
            (format!("activity_median_{t}ms"), num(self.activity_median)),
            (
                format!("collisions_window_{t}ms"),
                self.collisions_window.to_string(),
            ),
            (format!("e_diss_J_m_{t}ms"), num(self.e_diss)),
            (format!("com_lag_mm_{t}ms"), num(self.lag_mm)),
            (format!("vy_wall_m_s_{t}ms"), num(self.vy_wall)),
            (format!("vy_centre_m_s_{t}ms"), num(self.vy_centre)),
            (format!("phi_core_{t}ms"), num(self.phi_core)),
            (format!("cracks_{t}ms"), self.cracks.to_string()),
            (format!("spin_neighbour_{t}ms"), opt(self.spin_neighbour)),
            (format!("spin_active_{t}ms"), opt(self.spin_active)),
        ]
    }
}

impl PipeFallResult {
    /// A result with the run's parameters and nothing measured, for the
    /// run and its recorders to fill.
    pub(super) fn blank() -> Self {
        Self {
            params: PipeFallParams::default(),
            phi_bulk: None,
            phi_whole: 0.0,
            events: 0,
            collisions: 0,
            wall_s: 0.0,
            max_balance_rel: 0.0,
            max_balance_abs: 0.0,
            e_diss: 0.0,
            e_kin0: 0.0,
            exits: 0,
            max_overlap_rel: 0.0,
            panels: Vec::new(),
            cracks: 0,
            cracks_1ms: 0,
            widest_crack: None,
            shear: [None, None],
            prep: None,
            contrast: (Vec::new(), String::new()),
        }
    }

    /// The run's summary: deterministic fields for sweep tables (no wall
    /// time) and lines for people.
    pub fn summary(&self) -> Summary {
        Summary {
            fields: self.fields(),
            text: self.text(),
            wall_s: self.wall_s,
        }
    }

    /// The summary fields, in the order of `summary.csv`.
    fn fields(&self) -> Vec<(String, String)> {
        let mut fields: Vec<(String, String)> = vec![
            ("phi_bulk".into(), opt(self.phi_bulk)),
            ("phi_whole".into(), num(self.phi_whole)),
            ("events".into(), self.events.to_string()),
            ("collisions".into(), self.collisions.to_string()),
            ("exits".into(), self.exits.to_string()),
            ("max_balance_rel".into(), num(self.max_balance_rel)),
            ("max_overlap_rel".into(), num(self.max_overlap_rel)),
            ("e_kin0_J_m".into(), num(self.e_kin0)),
            ("e_diss_J_m".into(), num(self.e_diss)),
        ];
        fields.extend(self.prep_fields());
        for ps in &self.panels {
            fields.extend(ps.fields());
        }
        let crack = |f: fn(&(f64, f64, f64, f64)) -> f64| opt(self.widest_crack.as_ref().map(f));
        let [left, right] = self.shear;
        fields.extend([
            ("cracks".into(), self.cracks.to_string()),
            ("cracks_1ms".into(), self.cracks_1ms.to_string()),
            ("widest_crack_y_mm".into(), crack(|c| c.0)),
            ("widest_crack_width_mm".into(), crack(|c| c.1)),
            ("widest_crack_t_ms".into(), crack(|c| c.2)),
            ("widest_crack_lifetime_ms".into(), crack(|c| c.3)),
            ("shear_left_mm".into(), opt(left.map(|s| s.from_wall * 1e3))),
            ("shear_left_jump_m_s".into(), opt(left.map(|s| s.jump))),
            (
                "shear_right_mm".into(),
                opt(right.map(|s| s.from_wall * 1e3)),
            ),
            ("shear_right_jump_m_s".into(), opt(right.map(|s| s.jump))),
        ]);
        fields.extend(self.contrast.0.iter().cloned());
        fields
    }

    /// The preparation's fields (NaN for the geometric one).
    fn prep_fields(&self) -> [(String, String); 7] {
        let r = self.prep.as_ref();
        let f = |name: &str, x: Option<f64>| (name.to_string(), opt(x));
        [
            f("prep_ms", r.map(|r| r.t_ms)),
            f("prep_windows", r.map(|r| r.windows as f64)),
            f("prep_collisions", r.map(|r| r.collisions as f64)),
            f("prep_chi2", r.map(|r| r.chi2)),
            f(
                "hydrostatic_max_rel_err",
                r.map(|r| r.hydrostatic_max_rel_err),
            ),
            f("hydrostatic_max_z", r.map(|r| r.hydrostatic_max_z)),
            f("hydrostatic_slices", r.map(|r| r.slices_counted as f64)),
        ]
    }

    /// The summary lines.
    fn text(&self) -> Vec<String> {
        let p = &self.params;
        let rate = self.events as f64 / self.wall_s.max(1e-9);
        let mut text = vec![
            format!(
                "pipe-fall: {} disks (w0 = {} mm) to {} ms: {} events, {} collisions, {:.2} s wall time ({:.3} M events/s)",
                p.n,
                p.w0_mm,
                p.t_end_ms,
                self.events,
                self.collisions,
                self.wall_s,
                rate / 1e6
            ),
            format!(
                "initial packing fraction: bulk {}, whole pile {:.4}{}",
                self.phi_bulk.map_or("n/a".into(), |f| format!("{f:.4}")),
                self.phi_whole,
                if p.phi0 > 0.0 {
                    format!(" (target phi0 = {})", p.phi0)
                } else {
                    String::new()
                }
            ),
            self.prep_line(),
            self.wall_line(),
            self.crack_line(),
            self.contrast.1.clone(),
        ];
        let side = |s: Option<ShearLine>| {
            s.map_or("n/a".into(), |s| {
                format!("{:.2} mm (jump {:.3} m/s)", s.from_wall * 1e3, s.jump)
            })
        };
        text.push(format!(
            "broke along: {} from the left wall, {} from the right wall (largest jump of the mean v_y across the width)",
            side(self.shear[0]),
            side(self.shear[1])
        ));
        if let Some(end) = self.panels.last() {
            text.push(format!(
                "at {} ms: centre of mass {:.2} mm behind free fall; v_y wall layer {:.3} m/s, centre {:.3} m/s; core packing fraction {:.3}",
                end.t_ms, end.lag_mm, end.vy_wall, end.vy_centre, end.phi_core
            ));
        }
        let act: Vec<String> = self
            .panels
            .iter()
            .map(|ps| match ps.activity_mean {
                a if a.is_nan() => format!("{:.0} ms: n/a", ps.t_ms),
                a => format!("{:.0} ms: {a:.1}", ps.t_ms),
            })
            .collect();
        text.push(format!(
            "mean activity (collisions per disk in the last {} ms): {}",
            p.window_ms,
            act.join(", ")
        ));
        // The mean activity is NaN at a panel time without disks.
        if !self.panels.is_empty() && self.panels.iter().all(|ps| ps.activity_mean.is_nan()) {
            text.push(
                "fig1.png not drawn: no disk is left in the pipe at any panel time (n/a above)"
                    .into(),
            );
        }
        text.push(format!(
            "energy: dissipated {:.3e} J/m; balance closes to {:.1e} relative{}",
            self.e_diss,
            self.max_balance_rel,
            if self.exits > 0 {
                format!(" (not computed after the first of {} exits)", self.exits)
            } else {
                String::new()
            }
        ));
        text
    }

    /// The walls' line.
    fn wall_line(&self) -> String {
        let p = &self.params;
        match p.wall {
            params::WallKind::Flat => "walls: flat".to_string(),
            params::WallKind::Rough => format!(
                "walls: rough, wall disks of {} +- {} mm on {} mm centres, {} mm behind the wall line (wall seed {}); distances from the wall are from the wall disks' tips",
                p.wall_d_mm, p.wall_w0_mm, p.wall_spacing_mm, p.wall_recess_mm, p.wall_seed
            ),
        }
    }

    /// The cracks' line.
    fn crack_line(&self) -> String {
        match self.widest_crack {
            Some((y, w, t, life)) => format!(
                "cracks: {} found ({} lived >= 1 ms); widest {:.3} mm at y = {:.2} mm, first seen at {:.1} ms, lived {:.1} ms",
                self.cracks, self.cracks_1ms, w, y, t, life
            ),
            None => format!(
                "cracks: none (no gap >= {} mm spanning the pipe)",
                self.params.crack_gap_mm
            ),
        }
    }

    /// The preparation's line.
    fn prep_line(&self) -> String {
        match &self.prep {
            Some(r) if self.params.wall == params::WallKind::Flat => format!(
                "preparation: dynamic, {} ms ({} windows, {} collisions, chi2 {:.2}); at t = 0 sigma_yy L matches the weight above within {:.2} % ({:.1} standard errors) over {} slices",
                r.t_ms,
                r.windows,
                r.collisions,
                r.chi2,
                100.0 * r.hydrostatic_max_rel_err,
                r.hydrostatic_max_z,
                r.slices_counted
            ),
            Some(r) => format!(
                "preparation: dynamic, {} ms ({} windows, {} collisions, chi2 {:.2}); at t = 0 the rough walls carry {:.1} % of the weight above at most (their disks' normal forces have vertical parts; no hydrostatic balance expected)",
                r.t_ms,
                r.windows,
                r.collisions,
                r.chi2,
                100.0 * r.hydrostatic_max_rel_err,
            ),
            None => "preparation: geometric (the packing as built, carrying no weight)".into(),
        }
    }
}
