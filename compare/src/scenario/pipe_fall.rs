//! The seed paper's experiment (docs/model.md section 5): a dense packing of
//! disks falling in a vertical pipe once its bottom is removed.
//!
//! Protocol:
//! 1. Build the packing (`scene::packing::pipe_packing`, seeded): `N` disks
//!    with diameters uniform in `[d0 - w0, d0 + w0]` resting on a bottom
//!    between two flat side walls, with velocities of `sqrt(<v^2>) = v_rms`,
//!    prepared without dissipation or friction (all materials elastic and
//!    smooth).
//! 2. At `t = 0`, remove the bottom and switch dissipation and friction on:
//!    disk-disk `(eps, mu, beta0)`, side walls `(eps_w, mu_w, beta0_w)`
//!    (docs/model.md section 3), with the TC model of contact duration `t_c`
//!    (docs/model.md section 4).
//! 3. Run the event-driven engine to `t_end`, sampling every `sample` (and
//!    at the five Fig. 1 panel times `(2k + 1) t_end / 9`): activity,
//!    energies, packing-fraction profile, velocity profile and layers,
//!    centre of mass, cracks and spin order (the observables of
//!    [`crate::observables`]), into CSV tables kept in memory and written
//!    whole, atomically, at each checkpoint and at the end. Optionally,
//!    every sample also goes to frame exporters ([`run_exporting`],
//!    [`run_with`]: VTK for ParaView, extended XYZ for OVITO,
//!    [`crate::export`]).
//!
//!    Checkpoints ([`run_with`] with [`RunOptions`], docs/checkpoints.md):
//!    at sample times, the engine's exact checkpoint and the run's
//!    accumulated state ([`RunState`]) go into `checkpoint.bin`
//!    ([`crate::checkpoint`]); a run asked to stop (Ctrl-C) stops at the
//!    next sample with one; [`resume`] goes on from it and writes the same
//!    bytes as an uninterrupted run.
//! 4. Draw Fig. 1 (`fig1.png`) and the space-time packing fraction
//!    (`packing.png`), write the crack tracks and the summary.
//!
//! Energy bookkeeping: potential energy is measured from the removed
//! bottom (`y = 0`); the balance `E_kin + E_pot + E_diss - E(0)` is exact up
//! to round-off while no disk leaves (the outflow level lies 50 mm below the
//! bottom, which a free fall reaches after 0.1 s, beyond the 45 ms run); once
//! a disk has left, the balance is no longer computed (NaN), since the
//! engine does not report the energy a leaving disk carries.

pub mod both;
mod contrast;
pub mod engine;
mod figures;
pub mod params;
pub mod prep;

pub use params::PipeFallParams;

use super::{ParamInfo, Progress, Scenario, Summary};
use crate::checkpoint::{self, CheckpointData};
use crate::error::CompareError;
use crate::export::{vtk::VtkSeries, xyz::XyzSeries, Boundary, Exporter, Frame};
use crate::observables::activity::ActivityCounter;
use crate::observables::cracks::{find_cracks, CrackParams, CrackTracker};
use crate::observables::energy::Energies;
use crate::observables::profile::{core_fraction, packing_profile, Slices};
use crate::observables::spin::{
    neighbour_spin_correlation, weighted_spin_correlation, PairCounter,
};
use crate::observables::stress::{SliceStress, StressProfile};
use crate::observables::velocity::{
    centre_of_mass, free_fall, layer_velocities, shear_lines, velocity_profile, ShearLine,
};
use crate::observables::Pipe;
use crate::output::{create_dir, num, remove_temporaries, write_text, CsvOut};
use crate::params::{apply_all, Access};
use crate::render::fig1::{render_fig1_with_wall_disks, ActivityScale, Fig1Layout, Panel};
use crate::render::spacetime::{render_spacetime, SpaceTime, SpaceTimeStyle};
use scene::{CollisionRecord, Snapshot, WallRole};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Relative overlap (depth over contact distance) above which a run stops
/// as broken. Hard disks in contact overlap by round-off only (1e-16
/// relative per operation, some 1e-13 after many collisions); a micrometre
/// per metre is six orders of magnitude beyond that and still far below
/// anything visible, so crossing it means an engine bug.
pub const OVERLAP_BUG_REL: f64 = 1e-6;

/// The pipe-fall scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct PipeFall;

impl PipeFall {
    /// Parameters from `key=value` settings over the defaults, validated.
    ///
    /// A key may also be given by its name in `params.toml` (the `--set`
    /// key with its unit appended: `d0_mm`, `t_c_s`, `v_rms_m_s`), so the
    /// `params.toml` a run writes is a scenario file that reruns it.
    pub fn params_from(settings: &[(String, String)]) -> Result<PipeFallParams, CompareError> {
        let table = params::table();
        let settings: Vec<(String, String)> = settings
            .iter()
            .map(|(k, v)| (params::set_key(&table, k).to_string(), v.clone()))
            .collect();
        let mut p = PipeFallParams::default();
        apply_all(&table, "pipe-fall", &mut p, &settings)?;
        p.validate()?;
        Ok(p)
    }
}

impl Scenario for PipeFall {
    fn name(&self) -> &'static str {
        "pipe-fall"
    }

    fn about(&self) -> &'static str {
        "the seed paper's Fig. 1: a dense packing of disks falling in a vertical pipe (activity, cracks, spin order)"
    }

    fn params(&self) -> Vec<ParamInfo> {
        let mut d = PipeFallParams::default();
        params::table()
            .into_iter()
            .map(|q| {
                let default = match &q.access {
                    Access::F64(get, _) => format!("{}", get(&mut d)),
                    Access::Int(get, _, _) => format!("{}", get(&mut d)),
                    Access::Count(get, _, _) => format!("{}", get(&mut d)),
                    Access::Choice(..) => match q.key {
                        "grey" => d.grey.to_string(),
                        "queue" => params::queue_name(d.queue),
                        "wall" => d.wall.to_string(),
                        "search" => d.search.to_string(),
                        "prep" => d.prep.to_string(),
                        "engine" => d.engine.to_string(),
                        _ => String::new(),
                    },
                };
                ParamInfo {
                    key: q.key,
                    unit: q.unit.symbol(),
                    default,
                    expected: q.expected(),
                    help: q.help,
                }
            })
            .collect()
    }

    fn check(&self, settings: &[(String, String)]) -> Result<(), CompareError> {
        Self::params_from(settings).map(|_| ())
    }

    fn resolved(&self, settings: &[(String, String)]) -> Result<String, CompareError> {
        Self::params_from(settings)?.to_toml()
    }

    fn run(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Summary, CompareError> {
        let p = Self::params_from(settings)?;
        if p.engine == params::EngineKind::Both {
            return Ok(both::run_both(&p, out, progress)?.summary());
        }
        let r = run(&p, out, progress)?;
        Ok(r.summary())
    }

    /// With `engine = both`, the comparison of the two engines (series
    /// and metrics); otherwise the plain run's summary.
    fn run_comparison(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<crate::harness::Comparison, CompareError> {
        let p = Self::params_from(settings)?;
        if p.engine == params::EngineKind::Both {
            return both::run_both(&p, out, progress);
        }
        let r = run(&p, out, progress)?;
        Ok(crate::harness::Comparison::from_summary(
            self.name(),
            p.to_toml()?,
            r.summary(),
        ))
    }

    /// `compare converge pipe-fall --tc ...` varies the DEM's contact
    /// duration; the runs compare both engines (`engine = both` is set
    /// for them).
    fn dem_t_c_key(&self) -> Option<&'static str> {
        Some("dem_t_c")
    }

    fn converge_settings(&self) -> Vec<(String, String)> {
        vec![("engine".into(), "both".into())]
    }
}

/// Collects what the engine reports between samples.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Recorder {
    activity: ActivityCounter,
    /// Emptied at every sample ([`PairCounter::take`]) and checkpoints are
    /// taken at samples only, so a checkpoint has nothing to keep of it.
    #[serde(skip)]
    pairs: PairCounter,
    dissipated: f64,
    exits: usize,
    /// Collisions of each disk since t = 0 (for the frame exporters).
    counts: Vec<u64>,
    /// Engine time of the fall's `t = 0` (the end of the preparation; 0
    /// for the geometric one), s: the records reach the observables in the
    /// fall's time.
    t0: f64,
    /// The stress since the last sample.
    stress: StressProfile,
}

impl ed::Observer for Recorder {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collision(rec);
    }

    fn on_exit(&mut self, _id: usize, _time: f64) {
        self.exits += 1;
    }
}

impl dem::Observer for Recorder {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collision(rec);
    }

    fn on_exit(&mut self, _id: usize, _time: f64) {
        self.exits += 1;
    }
}

impl engine::PileObserver for Recorder {
    fn contact_impulse(&mut self, y_i: f64, r: scene::Vec2, dp: scene::Vec2) {
        self.stress.deposit(y_i, r, dp);
    }
}

impl Recorder {
    /// A collision (ED) or a completed contact (DEM, reported at its end
    /// with the time it began).
    fn collision(&mut self, rec: &CollisionRecord) {
        let rec = &CollisionRecord {
            time: rec.time - self.t0,
            ..*rec
        };
        self.activity.record(rec);
        self.stress.record(rec);
        self.pairs.record(rec);
        self.dissipated += rec.energy_lost;
        if let Some(c) = self.counts.get_mut(rec.i) {
            *c += 1;
        }
        if let scene::Partner::Disk(j) = rec.partner {
            if let Some(c) = self.counts.get_mut(j) {
                *c += 1;
            }
        }
    }
}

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
    pub prep: Option<prep::PrepReport>,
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

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "NaN".to_string(), num)
}

impl PipeFallResult {
    /// The run's summary: deterministic fields for sweep tables (no wall
    /// time) and lines for people.
    pub fn summary(&self) -> Summary {
        let p = &self.params;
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
        let r = self.prep.as_ref();
        fields.extend([
            ("prep_ms".into(), opt(r.map(|r| r.t_ms))),
            ("prep_windows".into(), opt(r.map(|r| r.windows as f64))),
            (
                "prep_collisions".into(),
                opt(r.map(|r| r.collisions as f64)),
            ),
            ("prep_chi2".into(), opt(r.map(|r| r.chi2))),
            (
                "hydrostatic_max_rel_err".into(),
                opt(r.map(|r| r.hydrostatic_max_rel_err)),
            ),
            (
                "hydrostatic_max_z".into(),
                opt(r.map(|r| r.hydrostatic_max_z)),
            ),
            (
                "hydrostatic_slices".into(),
                opt(r.map(|r| r.slices_counted as f64)),
            ),
        ]);
        for ps in &self.panels {
            let t = (ps.t_ms * 1e6).round() / 1e6;
            fields.extend([
                (format!("activity_{t}ms"), num(ps.activity_mean)),
                (format!("activity_median_{t}ms"), num(ps.activity_median)),
                (
                    format!("collisions_window_{t}ms"),
                    ps.collisions_window.to_string(),
                ),
                (format!("e_diss_J_m_{t}ms"), num(ps.e_diss)),
                (format!("com_lag_mm_{t}ms"), num(ps.lag_mm)),
                (format!("vy_wall_{t}ms"), num(ps.vy_wall)),
                (format!("vy_centre_{t}ms"), num(ps.vy_centre)),
                (format!("phi_core_{t}ms"), num(ps.phi_core)),
                (format!("cracks_{t}ms"), ps.cracks.to_string()),
                (format!("spin_neighbour_{t}ms"), opt(ps.spin_neighbour)),
                (format!("spin_active_{t}ms"), opt(ps.spin_active)),
            ]);
        }
        fields.extend([
            ("cracks".into(), self.cracks.to_string()),
            ("cracks_1ms".into(), self.cracks_1ms.to_string()),
            (
                "widest_crack_y_mm".into(),
                opt(self.widest_crack.map(|c| c.0)),
            ),
            (
                "widest_crack_width_mm".into(),
                opt(self.widest_crack.map(|c| c.1)),
            ),
            (
                "widest_crack_t_ms".into(),
                opt(self.widest_crack.map(|c| c.2)),
            ),
            (
                "widest_crack_lifetime_ms".into(),
                opt(self.widest_crack.map(|c| c.3)),
            ),
            (
                "shear_left_mm".into(),
                opt(self.shear[0].map(|s| s.from_wall * 1e3)),
            ),
            ("shear_left_jump".into(), opt(self.shear[0].map(|s| s.jump))),
            (
                "shear_right_mm".into(),
                opt(self.shear[1].map(|s| s.from_wall * 1e3)),
            ),
            (
                "shear_right_jump".into(),
                opt(self.shear[1].map(|s| s.jump)),
            ),
        ]);
        fields.extend(self.contrast.0.iter().cloned());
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
            match r {
                Some(r) if p.wall == params::WallKind::Flat => format!(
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
            },
            match p.wall {
                params::WallKind::Flat => "walls: flat".to_string(),
                params::WallKind::Rough => format!(
                    "walls: rough, wall disks of {} +- {} mm on {} mm centres, {} mm behind the wall line (wall seed {}); distances from the wall are from the wall disks' tips",
                    p.wall_d_mm, p.wall_w0_mm, p.wall_spacing_mm, p.wall_recess_mm, p.wall_seed
                ),
            },
        ];
        text.push(match self.widest_crack {
            Some((y, w, t, life)) => format!(
                "cracks: {} found ({} lived >= 1 ms); widest {:.3} mm at y = {:.2} mm, first seen at {:.1} ms, lived {:.1} ms",
                self.cracks, self.cracks_1ms, w, y, t, life
            ),
            None => format!("cracks: none (no gap >= {} mm spanning the pipe)", p.crack_gap_mm),
        });
        text.push(self.contrast.1.clone());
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
            .map(|ps| format!("{:.0} ms: {:.1}", ps.t_ms, ps.activity_mean))
            .collect();
        text.push(format!(
            "mean activity (collisions per disk in the last {} ms): {}",
            p.window_ms,
            act.join(", ")
        ));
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
        Summary {
            fields,
            text,
            wall_s: self.wall_s,
        }
    }
}

/// Sample times, ms: every `sample` from 0 to `t_end`, plus the panel
/// times (times closer than a picosecond count as one).
fn schedule_ms(p: &PipeFallParams) -> Vec<f64> {
    let n = (p.t_end_ms / p.sample_ms + 1e-9).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 * p.sample_ms).collect();
    t.extend(p.panel_times_ms());
    t.push(p.t_end_ms);
    t.retain(|&x| x <= p.t_end_ms);
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    t
}

struct Outputs {
    energy: CsvOut,
    centre: CsvOut,
    velocity: CsvOut,
    packing: CsvOut,
    cracks: CsvOut,
    spin: CsvOut,
    snapshots: CsvOut,
    stress: CsvOut,
    bands: CsvOut,
    arch: CsvOut,
    pile: CsvOut,
}

impl Outputs {
    fn create(out: &Path, toml: &str) -> Result<Self, CompareError> {
        Ok(Self {
            energy: CsvOut::create(
                out,
                "energy.csv",
                toml,
                &[
                    "t_ms",
                    "e_trans_J_m",
                    "e_rot_J_m",
                    "e_pot_J_m",
                    "e_diss_J_m",
                    "e_total_J_m",
                    "balance_J_m",
                    "balance_rel",
                    "n_present",
                    "collisions",
                    "collisions_window",
                    "activity_mean",
                    "activity_max",
                ],
            )?,
            centre: CsvOut::create(
                out,
                "centre.csv",
                toml,
                &[
                    "t_ms",
                    "y_cm_mm",
                    "y_free_mm",
                    "lag_mm",
                    "vy_cm",
                    "vy_free",
                    "vy_wall",
                    "vy_centre",
                ],
            )?,
            velocity: CsvOut::create(out, "velocity.csv", toml, &["t_ms", "x_mm", "vy", "n"])?,
            packing: CsvOut::create(out, "packing.csv", toml, &["t_ms", "y_mm", "phi"])?,
            cracks: CsvOut::create(
                out,
                "cracks.csv",
                toml,
                &[
                    "t_ms",
                    "track",
                    "y_mm",
                    "y_lo_mm",
                    "y_hi_mm",
                    "width_mm",
                    "min_width_mm",
                    "disks_above",
                    "disks_below",
                ],
            )?,
            spin: CsvOut::create(
                out,
                "spin.csv",
                toml,
                &["t_ms", "c_neighbour", "c_active", "active_pairs"],
            )?,
            snapshots: CsvOut::create(
                out,
                "snapshots.csv",
                toml,
                &[
                    "t_ms",
                    "id",
                    "x_mm",
                    "y_mm",
                    "vx",
                    "vy",
                    "spin",
                    "radius_mm",
                    "activity",
                ],
            )?,
            stress: CsvOut::create(out, "stress.csv", toml, &prep::STRESS_COLUMNS)?,
            bands: CsvOut::create(out, "bands.csv", toml, &contrast::BAND_COLUMNS)?,
            arch: CsvOut::create(out, "arch.csv", toml, &contrast::ARCH_COLUMNS)?,
            pile: CsvOut::create(
                out,
                "pile.csv",
                toml,
                &["t_ms", "phi_core", "cracks", "bands", "arch"],
            )?,
        })
    }

    /// The file names, in the order of [`Outputs::all`].
    const NAMES: [&'static str; 11] = [
        "energy.csv",
        "centre.csv",
        "velocity.csv",
        "packing.csv",
        "cracks.csv",
        "spin.csv",
        "snapshots.csv",
        "stress.csv",
        "bands.csv",
        "arch.csv",
        "pile.csv",
    ];

    fn all(&mut self) -> [&mut CsvOut; 11] {
        [
            &mut self.energy,
            &mut self.centre,
            &mut self.velocity,
            &mut self.packing,
            &mut self.cracks,
            &mut self.spin,
            &mut self.snapshots,
            &mut self.stress,
            &mut self.bands,
            &mut self.arch,
            &mut self.pile,
        ]
    }

    /// The tables so far, in the order of [`Outputs::NAMES`].
    fn bytes(&mut self) -> Result<Vec<Vec<u8>>, CompareError> {
        self.all()
            .into_iter()
            .map(|w| w.bytes().map(<[u8]>::to_vec))
            .collect()
    }

    /// Tables that go on from `bytes` ([`Outputs::bytes`]); the message
    /// says what is wrong if there are not as many as tables.
    fn resume(out: &Path, bytes: Vec<Vec<u8>>) -> Result<Self, String> {
        let n = bytes.len();
        let tables: [Vec<u8>; 11] = bytes
            .try_into()
            .map_err(|_| format!("it holds {n} CSV tables, expected 11"))?;
        let [energy, centre, velocity, packing, cracks, spin, snapshots, stress, bands, arch, pile] =
            tables;
        let t = |k: usize, b: Vec<u8>| CsvOut::resume(out, Self::NAMES[k], b);
        Ok(Self {
            energy: t(0, energy),
            centre: t(1, centre),
            velocity: t(2, velocity),
            packing: t(3, packing),
            cracks: t(4, cracks),
            spin: t(5, spin),
            snapshots: t(6, snapshots),
            stress: t(7, stress),
            bands: t(8, bands),
            arch: t(9, arch),
            pile: t(10, pile),
        })
    }

    /// Writes every table so far, each atomically.
    fn save(&mut self) -> Result<(), CompareError> {
        self.all().into_iter().try_for_each(CsvOut::save)
    }

    fn finish(mut self) -> Result<(), CompareError> {
        self.save()
    }
}

/// Removes the checkpoint of `out`, if there is one: a complete run does
/// not need it, and a new run must not leave an older run's checkpoint
/// beside its outputs.
fn remove_checkpoint(out: &Path) -> Result<(), CompareError> {
    let path = checkpoint::path_in(out);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CompareError::io(&path, e)),
        _ => Ok(()),
    }
}

/// The frame series of a run with `--vtk` / `--dump`, going on after the
/// frames at `times` (s) already written (none for a new run).
struct FrameSeries {
    vtk: Option<VtkSeries>,
    xyz: Option<XyzSeries>,
}

impl FrameSeries {
    /// Opens the series `opts` asks for. Their fixed geometry (the box of
    /// the XYZ `Lattice`, the walls and wall disks of the VTK boundary
    /// files) comes from the packing of `p`, built again here: it is
    /// deterministic, and a resumed run has no scene of its own.
    fn open(
        out: &Path,
        p: &PipeFallParams,
        opts: &RunOptions<'_>,
        times: &[f64],
    ) -> Result<Self, CompareError> {
        if !(opts.vtk || opts.dump) {
            return Ok(Self {
                vtk: None,
                xyz: None,
            });
        }
        let boundary = Boundary::of(&scene::packing::pipe_packing(&p.packing())?.scene);
        Ok(Self {
            vtk: if opts.vtk {
                let v = VtkSeries::resume(&out.join("vtk"), "disks", times)?;
                v.write_boundary(&boundary)?;
                Some(v)
            } else {
                None
            },
            xyz: if opts.dump {
                Some(XyzSeries::resume(&out.join("xyz"), "disks", times.len())?.in_box(&boundary))
            } else {
                None
            },
        })
    }

    fn list(&mut self) -> Vec<&mut dyn Exporter> {
        let mut v: Vec<&mut dyn Exporter> = Vec::new();
        if let Some(x) = self.vtk.as_mut() {
            v.push(x);
        }
        if let Some(x) = self.xyz.as_mut() {
            v.push(x);
        }
        v
    }
}

/// Runs the protocol (module docs) with parameters `p`, writing every
/// output into `out`.
pub fn run(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
) -> Result<PipeFallResult, CompareError> {
    run_exporting(p, out, progress, &mut [])
}

/// Runs like [`run`] and also hands every sample (every `sample` ms and the
/// panel times) to each of `exporters` as a [`Frame`] (the snapshot with
/// each disk's activity and collision count), then finishes them.
pub fn run_exporting(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
    exporters: &mut [&mut dyn Exporter],
) -> Result<PipeFallResult, CompareError> {
    let mut run = Run::start(p, out)?;
    run.drive(progress, exporters, &RunOptions::default())?;
    run.finish(exporters)
}

/// Runs like [`run`] with the frames, checkpoints and early stops of
/// `opts` (`docs/checkpoints.md`): a checkpoint `out/checkpoint.bin` at
/// the first sample at or after every `checkpoint_every_ms`, each with the
/// CSV tables so far; a stop with a final checkpoint at the first sample
/// after `opts.stop` is set. [`resume`] goes on from the checkpoint.
pub fn run_with(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<RunEnd, CompareError> {
    let run = Run::start(p, out)?;
    let frames = FrameSeries::open(out, p, opts, &[])?;
    go(run, frames, progress, opts)
}

/// Goes on with the run whose checkpoint is `out/checkpoint.bin`, with its
/// frames and checkpoint interval, to `t_end` or the next early stop of
/// `opts` (its `stop` and `stop_after_checkpoints`); the outputs are those
/// of the uninterrupted run, byte for byte (but `timing.toml`). Returns the
/// run's parameters and how it ended.
pub fn resume(
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<(PipeFallParams, RunEnd), CompareError> {
    let data = CheckpointData::read(out)?;
    let run = Run::resume(&data, out)?;
    let opts = RunOptions {
        vtk: data.vtk,
        dump: data.dump,
        checkpoint_every_ms: data.checkpoint_every_ms,
        ..*opts
    };
    let frames = FrameSeries::open(out, &run.p, &opts, &run.state.frame_times)?;
    let p = run.p.clone();
    Ok((p, go(run, frames, progress, &opts)?))
}

fn go(
    mut run: Run<'_>,
    mut frames: FrameSeries,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<RunEnd, CompareError> {
    let mut list = frames.list();
    if let Some((t_ms, checkpoint, in_prep)) = run.drive(progress, &mut list, opts)? {
        return Ok(RunEnd::Stopped {
            t_ms,
            checkpoint,
            in_prep,
        });
    }
    Ok(RunEnd::Done(Box::new(run.finish(&mut list)?)))
}

/// What the run keeps of its packing: enough to derive the frames of every
/// observable ([`Setup`]), so that a resumed run needs no packing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Geometry {
    /// x of the pipe's side walls, m.
    x_left: f64,
    x_right: f64,
    /// Top of the initial pile, m.
    top_m: f64,
    /// Packing fractions of the initial bulk and of the whole pile.
    phi_bulk: Option<f64>,
    phi_whole: f64,
    /// Gravity, m/s^2.
    gravity: [f64; 2],
}

/// The frames of the observables: fixed for a run, derived from its
/// parameters and [`Geometry`].
struct Setup {
    toml: String,
    pipe: Pipe,
    g: scene::Vec2,
    d0: f64,
    t_end: f64,
    slices: Slices,
    n_cols: usize,
    crack_params: CrackParams,
    panel_times_ms: [f64; 5],
    schedule: Vec<f64>,
}

impl Setup {
    fn new(p: &PipeFallParams, geo: &Geometry) -> Result<Self, CompareError> {
        // Rough walls: the observables' pipe ends at the wall disks' tips
        // (docs/rough-walls.md), where disks touch the wall.
        let inset = p.wall_inset_mm() * 1e-3;
        let pipe = Pipe::new(geo.x_left + inset, geo.x_right - inset);
        let g = scene::Vec2::new(geo.gravity[0], geo.gravity[1]);
        let d0 = p.d0_mm * 1e-3;
        // Fixed frames for the profiles: from below the deepest free fall to
        // above the pile (disks start at rest-ish, so none rises more than
        // v_rms^2 / 2g, a micrometre).
        let t_end = p.t_end_ms * 1e-3;
        let fall = 0.5 * g.length() * t_end * t_end + 3.0 * p.v_rms_m_s * t_end;
        let slice = p.slice_mm * 1e-3;
        let y_lo = ((-fall - 2.0 * d0) / slice).floor() * slice;
        let y_hi = geo.top_m + 2.0 * d0;
        let slices = Slices {
            y0: y_lo,
            dy: slice,
            n: ((y_hi - y_lo) / slice).ceil() as usize,
        };
        let n_cols = ((pipe.width() / (p.column_mm * 1e-3)).round() as usize).max(2);
        let mut crack_params = CrackParams::for_diameter(d0, pipe.width());
        crack_params.column_width = pipe.width() / n_cols as f64;
        crack_params.min_gap = p.crack_gap_mm * 1e-3;
        crack_params.min_disks_each_side =
            p.crack_layers * (pipe.width() / d0).round().max(1.0) as usize;
        Ok(Self {
            toml: p.to_toml()?,
            pipe,
            g,
            d0,
            t_end,
            slices,
            n_cols,
            crack_params,
            panel_times_ms: p.panel_times_ms(),
            schedule: schedule_ms(p),
        })
    }
}

/// A [`Snapshot`] in a serializable form (a Fig. 1 panel kept for the end).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SavedSnapshot {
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

/// Everything a pipe-fall run has accumulated between samples, besides the
/// engine and the CSV tables: the observers' state (activity counters, crack
/// tracker, energies, velocity-profile sums, the space-time series, the
/// Fig. 1 panels taken so far), the frames exported so far and the schedule
/// position. Serializable, so that a checkpoint ([`crate::checkpoint`])
/// carries it and a resumed run goes on exactly as an uninterrupted one.
/// Its encoding is part of the checkpoint format: a change of its fields
/// (or of the observers' state in it) goes with a new
/// [`crate::checkpoint::FORMAT_VERSION`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunState {
    geometry: Geometry,
    /// Index in the schedule of the next sample.
    next: usize,
    rec: Recorder,
    tracker: CrackTracker,
    /// Sample times, s, and packing profiles of the space-time picture.
    space_time_times: Vec<f64>,
    space_time_values: Vec<Vec<f64>>,
    /// Sums and sample counts of the velocity profile over `t > 0`.
    vprof_sum: Vec<f64>,
    vprof_samples: Vec<usize>,
    /// `(E(0), E_kin(0))`, J/m.
    e0: Option<(f64, f64)>,
    /// Centre-of-mass height and velocity at t = 0.
    cm0: (f64, f64),
    max_rel: f64,
    max_abs: f64,
    max_overlap: f64,
    panel_stats: Vec<PanelStats>,
    panels: Vec<(SavedSnapshot, Vec<u32>)>,
    /// Times, s, of the frames handed to exporters so far.
    frame_times: Vec<f64>,
    /// Wall time of the sessions before this one (a resumed run), s.
    wall_s: f64,
    /// The dynamic preparation while it runs (`None` once it is over, and
    /// for the geometric one).
    prep: Option<prep::Prep>,
    /// What the dynamic preparation reported once over.
    prep_report: Option<prep::PrepReport>,
    /// What `t = 0` does to the engine.
    fall_start: FallStart,
    /// Sample times, s, and `sigma_yy` profiles, Pa, of the stress picture.
    stress_times: Vec<f64>,
    stress_values: Vec<Vec<f64>>,
    /// The measures of the monodisperse contrast.
    contrast: contrast::Contrast,
}

/// The change at `t = 0` (protocol step 2): the bottom wall to remove and
/// the materials to switch on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct FallStart {
    /// Scene index of the bottom wall.
    bottom: usize,
    /// Disk-disk material.
    disk: scene::Material,
    /// Every wall's material, in scene order.
    walls: Vec<scene::Material>,
}

/// How a run is driven beyond its parameters: frames, checkpoints and
/// stopping (`compare run pipe-fall --vtk --dump --checkpoint-every T`,
/// Ctrl-C). `Default`: no frames, no checkpoint, never stops early.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Write VTK frames into `OUT/vtk` (`--vtk`).
    pub vtk: bool,
    /// Write extended-XYZ frames into `OUT/xyz` (`--dump`).
    pub dump: bool,
    /// Write a checkpoint at the first sample at or after every multiple of
    /// this simulated time, ms (`--checkpoint-every`; `None`: none).
    pub checkpoint_every_ms: Option<f64>,
    /// Once set (by a Ctrl-C handler), the run stops at the next sample with
    /// a final checkpoint.
    pub stop: Option<&'a AtomicBool>,
    /// Stop after writing this many checkpoints (tests of resume).
    pub stop_after_checkpoints: Option<usize>,
}

/// How a checkpointed run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// It reached `t_end`; every output is written and the checkpoint is
    /// removed.
    Done(Box<PipeFallResult>),
    /// It stopped early at a sample time, with a checkpoint and the CSV
    /// tables complete up to that time.
    Stopped {
        /// The sample time, ms (during the preparation: the time since it
        /// began).
        t_ms: f64,
        /// The checkpoint written.
        checkpoint: PathBuf,
        /// True if the run stopped during the dynamic preparation.
        in_prep: bool,
    },
}

/// A run in progress: parameters, frames, engine, state and tables.
struct Run<'a> {
    p: PipeFallParams,
    out: &'a Path,
    setup: Setup,
    engine: engine::PileEngine,
    state: RunState,
    outs: Outputs,
    started: Instant,
}

impl<'a> Run<'a> {
    /// Builds the packing and the engine at t = 0 (protocol steps 1 and 2).
    fn start(p: &PipeFallParams, out: &'a Path) -> Result<Self, CompareError> {
        p.validate()?;
        if p.engine == params::EngineKind::Both {
            return Err(CompareError::Inconsistent(
                "engine = both runs the two engines and compares them (pipe_fall::both::run_both); one run takes engine = ed or dem".into(),
            ));
        }
        create_dir(out)?;
        remove_checkpoint(out)?;
        let toml = p.to_toml()?;
        write_params(out, &toml)?;

        let packing = scene::packing::pipe_packing(&p.packing())?;
        let scene = &packing.scene;
        let pipe = Pipe::from_scene(scene).ok_or_else(|| {
            CompareError::Inconsistent("the packing has no pair of side walls".into())
        })?;
        let bottom = scene
            .wall_with_role(WallRole::Bottom)
            .ok_or_else(|| CompareError::Inconsistent("the packing has no bottom wall".into()))?;
        let started = Instant::now();

        let engine = engine::PileEngine::new(
            scene,
            (p.engine != params::EngineKind::Dem).then_some(ed::EdParams {
                t_c: p.t_c_s,
                queue: p.queue,
                neighbours: p.search.neighbours(),
                ..ed::EdParams::default()
            }),
            p.dem_params(),
        )?;
        let fall_start = FallStart {
            bottom,
            disk: p.disk_material(),
            walls: scene.materials_with_sides(p.wall_material()),
        };

        let geometry = Geometry {
            x_left: pipe.x_left,
            x_right: pipe.x_right,
            top_m: packing.top_m,
            phi_bulk: packing.bulk_fraction,
            phi_whole: packing.whole_fraction,
            gravity: [scene.gravity.x, scene.gravity.y],
        };
        let setup = Setup::new(p, &geometry)?;
        let radii: Vec<f64> = scene.disks.iter().map(|d| d.radius()).collect();
        let stress = StressProfile::new(&setup.slices, setup.pipe.width(), radii, 0.0);
        let prep = (p.prep == params::Prep::Dynamic)
            .then(|| prep::Prep::new(p, &stress, setup.g.length()));
        let state = RunState {
            geometry,
            next: 0,
            rec: Recorder {
                activity: ActivityCounter::new(scene.disks.len(), p.window_ms * 1e-3),
                pairs: PairCounter::new(),
                dissipated: 0.0,
                exits: 0,
                counts: vec![0; scene.disks.len()],
                t0: 0.0,
                stress,
            },
            tracker: CrackTracker::new(0.5 * setup.d0),
            space_time_times: Vec::new(),
            space_time_values: Vec::new(),
            vprof_sum: vec![0.0; setup.n_cols],
            vprof_samples: vec![0; setup.n_cols],
            e0: None,
            cm0: (0.0, 0.0),
            max_rel: 0.0,
            max_abs: 0.0,
            max_overlap: 0.0,
            panel_stats: Vec::new(),
            panels: Vec::new(),
            frame_times: Vec::new(),
            wall_s: 0.0,
            prep,
            prep_report: None,
            fall_start,
            stress_times: Vec::new(),
            stress_values: Vec::new(),
            contrast: contrast::Contrast::new(&setup.slices, packing.top_m, setup.d0),
        };
        let outs = Outputs::create(out, &toml)?;
        let mut run = Self {
            p: p.clone(),
            out,
            setup,
            engine,
            state,
            outs,
            started,
        };
        if run.state.prep.is_none() {
            run.begin_fall()?;
        }
        Ok(run)
    }

    /// Protocol step 2, `t = 0`: the bottom goes, dissipation and friction
    /// come on, and the fall's clock starts at the engine's current time.
    fn begin_fall(&mut self) -> Result<(), CompareError> {
        let fs = &self.state.fall_start;
        self.engine.remove_wall(fs.bottom)?;
        self.engine.set_materials(fs.disk, &fs.walls)?;
        self.state.rec.t0 = self.engine.time();
        self.state.rec.stress.restart(0.0);
        // The activity front's slices: the pile as it is at t = 0.
        let top = prep::pile_top(&self.engine.snapshot());
        self.state.contrast = contrast::Contrast::new(&self.setup.slices, top, self.setup.d0);
        Ok(())
    }

    /// Rebuilds a run from the checkpoint `data` read from `out`.
    fn resume(data: &CheckpointData, out: &'a Path) -> Result<Self, CompareError> {
        let path = checkpoint::path_in(out);
        let bad = |message: String| CompareError::Checkpoint {
            path: path.clone(),
            message,
        };
        if data.scenario != PipeFall.name() {
            return Err(bad(format!(
                "it is a checkpoint of scenario '{}'; only pipe-fall runs resume",
                data.scenario
            )));
        }
        let p = PipeFallParams::from_toml(&data.params_toml)
            .and_then(|p| p.validate().map(|()| p))
            .map_err(|e| bad(format!("its parameters are refused: {e}")))?;
        if p.seed != data.seed {
            return Err(bad(format!(
                "its parameters have seed {} but it was written for seed {}",
                p.seed, data.seed
            )));
        }
        let engine =
            engine::PileEngine::from_checkpoint(p.engine == params::EngineKind::Dem, &data.engine)
                .map_err(bad)?;
        let (state, csv): (RunState, Vec<Vec<u8>>) = checkpoint::decode(&data.state, &path)?;
        let setup = Setup::new(&p, &state.geometry)?;
        let t_ok = match &state.prep {
            Some(prep) => state.next == 0 && prep.time() * 1e3 == data.t_ms,
            None => setup
                .schedule
                .get(state.next.wrapping_sub(1))
                .is_some_and(|&t| t == data.t_ms),
        };
        if !t_ok || state.next >= setup.schedule.len() {
            return Err(bad(format!(
                "its run state (sample {} at {} ms) does not fit the schedule of its parameters ({} samples)",
                state.next,
                data.t_ms,
                setup.schedule.len()
            )));
        }
        create_dir(out)?;
        // A run killed while writing may have left temporaries; what they
        // were to hold is written again from the checkpoint on.
        for d in [out.to_path_buf(), out.join("vtk"), out.join("xyz")] {
            remove_temporaries(&d)?;
        }
        write_params(out, &setup.toml)?;
        let outs = Outputs::resume(out, csv).map_err(bad)?;
        Ok(Self {
            p,
            out,
            setup,
            engine,
            state,
            outs,
            started: Instant::now(),
        })
    }

    /// True once every sample is taken.
    fn done(&self) -> bool {
        self.state.next >= self.setup.schedule.len()
    }

    /// Runs the engine to the next sample time and records every
    /// observable there (protocol step 3); returns the time, ms.
    fn sample(&mut self, exporters: &mut [&mut dyn Exporter]) -> Result<f64, CompareError> {
        let Self {
            p,
            setup,
            engine,
            state: st,
            outs,
            ..
        } = self;
        let (pipe, g, d0) = (&setup.pipe, setup.g, setup.d0);
        let tm = setup.schedule[st.next];
        let t = tm * 1e-3;
        let rec = &mut st.rec;
        engine.run_until(rec.t0 + t, rec, &|e| collapse(e, p))?;
        let mut snap = engine.snapshot();
        // The fall's clock (the engine's less t0 would round).
        snap.time = t;
        for (rel, what) in engine.overlaps() {
            st.max_overlap = st.max_overlap.max(rel);
            if rel > OVERLAP_BUG_REL {
                return Err(CompareError::Overlap { time_s: t, what });
            }
        }
        let act = rec.activity.activity(t);
        let window_events = rec.activity.events_in_window(t);
        for x in exporters.iter_mut() {
            x.frame(&Frame {
                snap: &snap,
                activity: &act,
                collisions: &rec.counts,
            })?;
        }
        if !exporters.is_empty() {
            st.frame_times.push(snap.time);
        }

        // Energies.
        let e = Energies::of(&snap, g);
        let total = e.mechanical() + rec.dissipated;
        let (e_start, _) = *st.e0.get_or_insert((e.mechanical(), e.kinetic()));
        let (bal, bal_rel) = if rec.exits == 0 {
            let b = total - e_start;
            (b, b / e_start.abs())
        } else {
            (f64::NAN, f64::NAN)
        };
        if bal_rel.is_nan() {
            st.max_rel = f64::NAN;
        } else if !st.max_rel.is_nan() {
            st.max_rel = st.max_rel.max(bal_rel.abs());
            st.max_abs = st.max_abs.max(bal.abs());
        }
        let present: Vec<u32> = snap.id.iter().map(|&i| act[i]).collect();
        let mean_act = present.iter().map(|&a| a as f64).sum::<f64>() / present.len().max(1) as f64;
        let max_act = present.iter().copied().max().unwrap_or(0);
        outs.energy.row([
            num(tm),
            num(e.translational),
            num(e.rotational),
            num(e.potential),
            num(rec.dissipated),
            num(total),
            num(bal),
            num(bal_rel),
            snap.len().to_string(),
            rec.activity.total().to_string(),
            window_events.to_string(),
            num(mean_act),
            max_act.to_string(),
        ])?;

        // Centre of mass and layers.
        let (y_cm, vy_cm) = centre_of_mass(&snap);
        if t == 0.0 {
            st.cm0 = (y_cm, vy_cm);
        }
        let (y_free, vy_free) = free_fall(st.cm0.0, st.cm0.1, g.y, t);
        let (vy_wall, vy_centre) = layer_velocities(&snap, pipe, d0);
        outs.centre.row([
            num(tm),
            num(y_cm * 1e3),
            num(y_free * 1e3),
            num((y_cm - y_free) * 1e3),
            num(vy_cm),
            num(vy_free),
            num(vy_wall),
            num(vy_centre),
        ])?;

        // Velocity profile.
        let prof = velocity_profile(&snap, pipe, setup.n_cols);
        for (k, &(x, vy, n)) in prof.iter().enumerate() {
            outs.velocity
                .row([num(tm), num(x * 1e3), num(vy), n.to_string()])?;
            if t > 0.0 && vy.is_finite() {
                st.vprof_sum[k] += vy;
                st.vprof_samples[k] += 1;
            }
        }

        // Packing profile.
        let phi = packing_profile(&snap, pipe, &setup.slices);
        for (k, &f) in phi.iter().enumerate() {
            outs.packing
                .row([num(tm), num(setup.slices.centre(k) * 1e3), num(f)])?;
        }
        st.space_time_times.push(t);

        // Cracks.
        let cracks = find_cracks(&snap, pipe, &setup.crack_params);
        let ids = st.tracker.update(t, &cracks);
        for (c, &id) in cracks.iter().zip(&ids) {
            outs.cracks.row([
                num(tm),
                id.to_string(),
                num(c.y * 1e3),
                num(c.y_lo * 1e3),
                num(c.y_hi * 1e3),
                num(c.width * 1e3),
                num(c.min_width * 1e3),
                c.disks_above.to_string(),
                c.disks_below.to_string(),
            ])?;
        }

        // Spin order.
        let c_n = neighbour_spin_correlation(&snap, p.spin_tol);
        let pairs = rec.pairs.take();
        let c_a = weighted_spin_correlation(&snap, &pairs);
        outs.spin
            .row([num(tm), opt(c_n), opt(c_a), pairs.len().to_string()])?;

        // Stress since the last sample; at t = 0 the preparation's last
        // window (the pile as it was when the bottom went).
        rec.stress.sample(&snap, g.length());
        // The error column is the preparation's only: the momentum-based
        // estimate assumes a pile at rest.
        let rows: Vec<(SliceStress, f64, bool)> = match (&st.prep_report, t == 0.0) {
            (Some(r), true) => r.profile.iter().map(|&(s, c)| (s, s.yy_noise, c)).collect(),
            _ => rec
                .stress
                .stress(t)
                .into_iter()
                .map(|s| (s, f64::NAN, false))
                .collect(),
        };
        for (s, e, c) in &rows {
            outs.stress.row(prep::stress_row("fall", tm, s, *e, *c))?;
        }
        let sigma_yy: Vec<f64> = rows.iter().map(|r| r.0.yy).collect();
        let (n_bands, arch) = st.contrast.sample(
            t,
            &snap,
            &act,
            (pipe, &setup.slices, d0, p.spin_tol),
            &phi,
            &sigma_yy,
            &mut outs.bands,
            &mut outs.arch,
        )?;
        outs.pile.row([
            num(tm),
            num(core_fraction(&snap, pipe)),
            cracks.len().to_string(),
            n_bands.to_string(),
            u8::from(arch).to_string(),
        ])?;
        st.space_time_values.push(phi);
        st.stress_times.push(t);
        st.stress_values.push(sigma_yy);
        rec.stress.restart(t);

        // Panels.
        if setup
            .panel_times_ms
            .iter()
            .any(|&pt| (pt - tm).abs() < 2e-9)
        {
            for k in 0..snap.len() {
                outs.snapshots.row([
                    num(tm),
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
            st.panel_stats.push(PanelStats {
                t_ms: tm,
                activity_mean: mean_act,
                activity_median: median(&present),
                collisions_window: window_events,
                e_diss: rec.dissipated,
                lag_mm: (y_cm - y_free) * 1e3,
                vy_wall,
                vy_centre,
                phi_core: core_fraction(&snap, pipe),
                cracks: cracks.len(),
                spin_neighbour: c_n,
                spin_active: c_a,
            });
            st.panels.push(((&snap).into(), act));
        }
        st.next += 1;
        Ok(tm)
    }

    /// Wall time of the simulation and its sampling so far, over every
    /// session of the run, s.
    fn wall_s(&self) -> f64 {
        self.state.wall_s + self.started.elapsed().as_secs_f64()
    }

    /// Writes the CSV tables so far and then the checkpoint, each
    /// atomically; `t_ms` is the sample just taken.
    fn checkpoint(&mut self, t_ms: f64, opts: &RunOptions<'_>) -> Result<PathBuf, CompareError> {
        self.outs.save()?;
        let prior = self.state.wall_s;
        self.state.wall_s = self.wall_s();
        let csv = self.outs.bytes()?;
        let state = checkpoint::encode(&(&self.state, &csv));
        self.state.wall_s = prior;
        let data = CheckpointData {
            scenario: PipeFall.name().into(),
            compare_version: env!("CARGO_PKG_VERSION").into(),
            params_toml: self.setup.toml.clone(),
            seed: self.p.seed,
            t_ms,
            checkpoint_every_ms: opts.checkpoint_every_ms,
            vtk: opts.vtk,
            dump: opts.dump,
            engine: self.engine.checkpoint_bytes()?,
            state: state?,
        };
        data.write(self.out)
    }

    /// Takes the samples left, with checkpoints and early stops as `opts`
    /// says; `None` once the last sample is taken, else the time and the
    /// checkpoint of the early stop.
    fn drive(
        &mut self,
        progress: &dyn Progress,
        exporters: &mut [&mut dyn Exporter],
        opts: &RunOptions<'_>,
    ) -> Result<Option<(f64, PathBuf, bool)>, CompareError> {
        let every = opts.checkpoint_every_ms;
        let mut written = 0;
        // The dynamic preparation, window by window, with checkpoints at
        // window ends on the preparation's own clock.
        if let Some(prep) = &self.state.prep {
            let mut next_checkpoint = match prep.time() {
                0.0 => every,
                t => next_after(every, t * 1e3),
            };
            loop {
                let Self {
                    engine,
                    state,
                    outs,
                    ..
                } = self;
                let Some(prep) = state.prep.as_mut() else {
                    break;
                };
                match prep.advance(engine, &mut outs.stress)? {
                    prep::PrepStep::Window(tm) => {
                        // The fall has not begun: its clock shows 0, the
                        // events counter moves.
                        progress.update(0.0, self.setup.t_end, self.engine.events());
                        if let Some(path) =
                            self.checkpoint_point(tm, opts, &mut next_checkpoint, &mut written)?
                        {
                            return Ok(Some((tm, path, true)));
                        }
                    }
                    prep::PrepStep::Done(report) => {
                        state.prep = None;
                        state.prep_report = Some(*report);
                        self.begin_fall()?;
                    }
                }
            }
        }
        let mut next_checkpoint = match self.state.next {
            0 => every,
            k => next_after(every, self.setup.schedule[k - 1]),
        };
        while !self.done() {
            let tm = self.sample(exporters)?;
            progress.update(tm * 1e-3, self.setup.t_end, self.engine.events());
            if self.done() {
                break;
            }
            if let Some(path) =
                self.checkpoint_point(tm, opts, &mut next_checkpoint, &mut written)?
            {
                return Ok(Some((tm, path, false)));
            }
        }
        Ok(None)
    }

    /// At a sample or window end `tm` (ms): writes a checkpoint if one is
    /// due (`next`, moved on to the following one) or a stop was asked
    /// for, counting it in `written`; returns its path if the run must
    /// stop now.
    fn checkpoint_point(
        &mut self,
        tm: f64,
        opts: &RunOptions<'_>,
        next: &mut Option<f64>,
        written: &mut usize,
    ) -> Result<Option<PathBuf>, CompareError> {
        let stop = opts.stop.is_some_and(|s| s.load(Ordering::SeqCst));
        let due = next.is_some_and(|tc| tm + 1e-9 >= tc);
        if !(stop || due) {
            return Ok(None);
        }
        let path = self.checkpoint(tm, opts)?;
        *written += 1;
        *next = next_after(opts.checkpoint_every_ms, tm);
        let enough = opts.stop_after_checkpoints.is_some_and(|n| *written >= n);
        Ok((stop || enough).then_some(path))
    }

    /// Protocol step 4: crack tracks, figures, summary and timing; removes
    /// the checkpoint, which a complete run no longer needs.
    fn finish(self, exporters: &mut [&mut dyn Exporter]) -> Result<PipeFallResult, CompareError> {
        let wall_s = self.wall_s();
        let Self {
            p,
            out,
            setup,
            engine,
            state: st,
            outs,
            ..
        } = self;
        let p = &p;
        outs.finish()?;
        for x in exporters.iter_mut() {
            x.finish()?;
        }
        let (toml, pipe, d0, t_end) = (&setup.toml, &setup.pipe, setup.d0, setup.t_end);
        let tracker = &st.tracker;
        let panels: Vec<(Snapshot, &[u32])> = st
            .panels
            .iter()
            .map(|(s, a)| (s.into(), a.as_slice()))
            .collect();
        let space_time = SpaceTime {
            times: st.space_time_times,
            y0: setup.slices.y0,
            dy: setup.slices.dy,
            values: st.space_time_values,
        };
        let slices = &setup.slices;
        let n_cols = setup.n_cols;
        let (vprof_sum, vprof_samples) = (&st.vprof_sum, &st.vprof_samples);
        // Crack tracks.
        let mut tracks_out = CsvOut::create(
            out,
            "crack_tracks.csv",
            toml,
            &[
                "track",
                "t_first_ms",
                "t_last_ms",
                "lifetime_ms",
                "y_first_mm",
                "y_last_mm",
                "max_width_mm",
                "samples",
            ],
        )?;
        for tr in tracker.tracks() {
            tracks_out.row([
                tr.id.to_string(),
                num(tr.t_first * 1e3),
                num(tr.t_last * 1e3),
                num(tr.lifetime() * 1e3),
                num(tr.y_first * 1e3),
                num(tr.y_last * 1e3),
                num(tr.max_width * 1e3),
                tr.samples.to_string(),
            ])?;
        }
        tracks_out.finish()?;
        let widest = tracker
            .tracks()
            .iter()
            .max_by(|a, b| a.max_width.total_cmp(&b.max_width).then(b.id.cmp(&a.id)))
            .map(|tr| {
                (
                    tr.y_first * 1e3,
                    tr.max_width * 1e3,
                    tr.t_first * 1e3,
                    tr.lifetime() * 1e3,
                )
            });
        let cracks_1ms = tracker.lasting(1e-3);

        // Figures.
        let mut y_min = f64::INFINITY;
        let mut y_max = f64::NEG_INFINITY;
        for (s, _) in &panels {
            for (q, a) in s.pos.iter().zip(&s.radius) {
                y_min = y_min.min(q.y - a);
                y_max = y_max.max(q.y + a);
            }
        }
        if y_min.is_finite() {
            let layout = Fig1Layout {
                px_per_m: p.px_per_mm * 1e3,
                y_lo: y_min - 0.5 * d0,
                y_hi: y_max + 0.5 * d0,
            };
            let scale = ActivityScale {
                kind: p.grey,
                ..ActivityScale::default()
            };
            let fig_panels: Vec<Panel<'_>> = panels
                .iter()
                .map(|(s, a)| Panel {
                    snap: s,
                    activity: a,
                    label: format!("{} ms", (s.time * 1e3 * 100.0).round() / 100.0),
                })
                .collect();
            // The picture spans the flat walls, with the wall disks.
            let inset = p.wall_inset_mm() * 1e-3;
            let walls = Pipe::new(pipe.x_left - inset, pipe.x_right + inset);
            let wall_disks = scene::packing::wall_rows(&p.packing(), layout.y_hi)?;
            render_fig1_with_wall_disks(&fig_panels, &walls, &wall_disks, &layout, &scale)
                .write_png(&out.join("fig1.png"))?;
        }
        let style = SpaceTimeStyle {
            // Dense packings sit between 0.7 and 0.9: white at 0.5 shows their
            // dilution; anything more dilute is white too.
            v_min: 0.5,
            v_max: 0.9,
            plot_w: (space_time.times.len() * 6).clamp(200, 900),
            px_per_slice: ((400.0 / slices.n as f64).ceil() as usize).clamp(1, 8),
            title: format!("packing fraction, {} mm slices", p.slice_mm),
            t_tick: tick(t_end),
            y_tick: 10e-3,
        };
        render_spacetime(&space_time, &style).write_png(&out.join("packing.png"))?;
        // The stress picture's black: the largest weight above at t = 0
        // (the bottom of the pile at rest), or without a preparation the
        // largest stress seen.
        let finite_max =
            |v: &mut dyn Iterator<Item = f64>| v.filter(|x| x.is_finite()).fold(0.0, f64::max);
        let stress_max = match &st.prep_report {
            Some(r) => finite_max(&mut r.profile.iter().map(|(s, _)| s.weight)),
            None => finite_max(&mut st.stress_values.iter().flatten().copied()),
        };
        let stress_st = SpaceTime {
            times: st.stress_times,
            y0: setup.slices.y0,
            dy: setup.slices.dy,
            values: st.stress_values,
        };
        figures::write_stress_spacetime(
            &stress_st,
            stress_max,
            tick(t_end),
            &out.join("stress.png"),
        )?;
        if let Some(r) = &st.prep_report {
            figures::write_hydrostatic(r, pipe.width(), &out.join("hydrostatic.png"))?;
        }

        let mean_prof: Vec<(f64, f64, usize)> = (0..n_cols)
            .map(|k| {
                let x = pipe.x_left + (k as f64 + 0.5) * pipe.width() / n_cols as f64;
                let v = if vprof_samples[k] > 0 {
                    vprof_sum[k] / vprof_samples[k] as f64
                } else {
                    f64::NAN
                };
                (x, v, vprof_samples[k])
            })
            .collect();
        let (sl, sr) = shear_lines(&mean_prof, pipe);
        let (_, e_kin0) = st.e0.expect("the schedule has at least t = 0");
        let result = PipeFallResult {
            params: p.clone(),
            phi_bulk: st.geometry.phi_bulk,
            phi_whole: st.geometry.phi_whole,
            events: engine.events(),
            collisions: st.rec.activity.total(),
            wall_s,
            max_balance_rel: st.max_rel,
            max_balance_abs: st.max_abs,
            e_diss: st.rec.dissipated,
            e_kin0,
            exits: st.rec.exits,
            max_overlap_rel: st.max_overlap,
            panels: st.panel_stats,
            cracks: tracker.tracks().len(),
            cracks_1ms,
            widest_crack: widest,
            shear: [sl, sr],
            prep: st.prep_report.clone(),
            contrast: (st.contrast.fields(), st.contrast.text()),
        };
        let summary = result.summary();
        let mut s = CsvOut::create(
            out,
            "summary.csv",
            toml,
            &summary
                .fields
                .iter()
                .map(|f| f.0.as_str())
                .collect::<Vec<_>>(),
        )?;
        s.row(summary.fields.iter().map(|f| f.1.as_str()))?;
        s.finish()?;
        write_text(
            &out.join("timing.toml"),
            &format!(
                "wall_s = {}\nevents = {}\nevents_per_s = {}\n",
                wall_s,
                result.events,
                result.events as f64 / wall_s.max(1e-9)
            ),
        )?;
        remove_checkpoint(out)?;
        Ok(result)
    }
}

/// The first multiple of the checkpoint interval `every` (ms) after `tm`
/// (ms; times within a picosecond of a multiple count as on it); `None`
/// without an interval.
fn next_after(every: Option<f64>, tm: f64) -> Option<f64> {
    every.map(|dt| ((tm + 1e-9) / dt).floor() * dt + dt)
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

/// Writes the run's `params.toml`: the parameters' TOML under
/// `scenario = "pipe-fall"`, a scenario file that reruns the run.
fn write_params(out: &Path, toml: &str) -> Result<(), CompareError> {
    write_text(
        &out.join("params.toml"),
        &format!("scenario = \"pipe-fall\"\n{toml}"),
    )
}

/// Wraps an engine error; a collapse suggests the TC model.
fn collapse(e: ed::EdError, p: &PipeFallParams) -> CompareError {
    match e {
        ed::EdError::InelasticCollapse { .. } => CompareError::Collapse {
            t_c: p.t_c_s,
            suggest: if p.t_c_s > 0.0 {
                10.0 * p.t_c_s
            } else {
                PipeFallParams::default().t_c_s
            },
            source: e,
        },
        e => CompareError::Engine(e),
    }
}

/// A tick spacing giving 3 to 10 ticks over `t_end` s: 1, 2 or 5 times a
/// power of ten.
fn tick(t_end: f64) -> f64 {
    let raw = t_end / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}
