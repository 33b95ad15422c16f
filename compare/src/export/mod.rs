//! Frame exporters for the field's viewers and libraries: VTK XML
//! unstructured grids with a `.pvd` series for ParaView, pyvista and meshio
//! ([`vtk`]), and extended XYZ for OVITO and ASE ([`xyz`]).
//!
//! A [`Frame`] is one sample of a run: the engine-independent
//! [`Snapshot`] plus two per-disk counters, the activity (collisions in the
//! activity window, docs/model.md section 5) and the collision count since
//! t = 0. Every exporter writes the same per-disk fields: position, radius,
//! velocity, spin, activity, collision count and id, in SI units (m, m/s,
//! rad/s, s). Each file is written atomically ([`write_atomic`], from
//! [`crate::output`]: a temporary file in the same folder, then a rename), so a crash leaves
//! every file complete or absent. `docs/output-formats.md` says how to open
//! them.

pub mod vtk;
pub mod xyz;

use crate::error::CompareError;
use scene::{Rect, Scene, Snapshot, Vec2};
use std::path::Path;

/// One sample of a run, as the exporters see it.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The disks present (ids, positions, velocities, spins, radii).
    pub snap: &'a Snapshot,
    /// Activity of each disk, indexed by scene id (collisions in the
    /// activity window).
    pub activity: &'a [u32],
    /// Collisions of each disk since t = 0, indexed by scene id.
    pub collisions: &'a [u64],
}

impl Frame<'_> {
    /// Checks that the counters cover every id of the snapshot.
    pub fn check(&self) -> Result<(), CompareError> {
        let max_id = self.snap.id.iter().copied().max();
        if let Some(m) = max_id {
            if m >= self.activity.len() || m >= self.collisions.len() {
                return Err(CompareError::Inconsistent(format!(
                    "frame at t = {} s has disk id {m} but counters for {} (activity) and {} (collisions) disks",
                    self.snap.time,
                    self.activity.len(),
                    self.collisions.len()
                )));
            }
        }
        Ok(())
    }
}

/// The fixed geometry of a run, for the exporters: the domain (the box an
/// XYZ `Lattice` gives), the walls as segments clipped to the domain, and
/// the immobile wall disks of rough walls. All in m.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// The scene's domain.
    pub domain: Rect,
    /// Which directions are periodic (`x`, `y`).
    pub periodic: [bool; 2],
    /// Each wall's name and the two ends of its segment inside the domain.
    pub walls: Vec<(String, Vec2, Vec2)>,
    /// The wall disks: centre, radius and the index of their wall.
    pub wall_disks: Vec<(Vec2, f64, usize)>,
    /// The frames' thickness out of the plane: the largest disk diameter
    /// (the third edge of an XYZ `Lattice`, which must not be zero).
    pub thickness: f64,
}

impl Boundary {
    /// The boundary of `scene`: every wall line clipped to the domain (a
    /// wall that misses it is left out).
    pub fn of(scene: &Scene) -> Self {
        let walls = scene
            .walls
            .iter()
            .filter_map(|w| {
                clip(scene.domain, w.point(), w.normal().perp())
                    .map(|(a, b)| (w.name.clone(), a, b))
            })
            .collect();
        let wall_disks = scene
            .wall_disks
            .iter()
            .map(|w| (w.pos, w.radius(), w.wall))
            .collect();
        let thickness = 2.0 * scene.disks.iter().map(|d| d.radius()).fold(0.0, f64::max);
        Self {
            domain: scene.domain,
            periodic: [scene.periodic.x, scene.periodic.y],
            walls,
            wall_disks,
            thickness: if thickness > 0.0 { thickness } else { 1.0 },
        }
    }
}

/// The part of the line `p + s t` inside `r` (slab clipping), if any.
fn clip(r: Rect, p: Vec2, t: Vec2) -> Option<(Vec2, Vec2)> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (p, t, min, max) in [(p.x, t.x, r.min.x, r.max.x), (p.y, t.y, r.min.y, r.max.y)] {
        if t == 0.0 {
            if p < min || p > max {
                return None;
            }
        } else {
            let (a, b) = ((min - p) / t, (max - p) / t);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
    }
    (lo <= hi && lo.is_finite() && hi.is_finite()).then(|| (p + lo * t, p + hi * t))
}

/// Removes the frame files `{stem}_NNNNNN.{ext}` (six digits, any of
/// `exts`) numbered `from` or higher from `dir`, and nothing else: the
/// frames an earlier run (or, on resume, the interrupted run after its
/// checkpoint) left there, which would otherwise sit beside the new series.
/// Returns how many were removed; a missing folder has none.
pub fn remove_stale_frames(
    dir: &Path,
    stem: &str,
    exts: &[&str],
    from: usize,
) -> Result<usize, CompareError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(CompareError::io(dir, e)),
    };
    let mut removed = 0;
    for entry in entries {
        let entry = entry.map_err(|e| CompareError::io(dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some((body, ext)) = name.rsplit_once('.') else {
            continue;
        };
        let Some(num) = body.strip_prefix(stem).and_then(|b| b.strip_prefix('_')) else {
            continue;
        };
        let numbered = num.len() == 6 && num.bytes().all(|b| b.is_ascii_digit());
        if numbered && exts.contains(&ext) && num.parse::<usize>().is_ok_and(|k| k >= from) {
            let path = entry.path();
            std::fs::remove_file(&path).map_err(|e| CompareError::io(&path, e))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Receives the frames of a run.
pub trait Exporter {
    /// Writes one frame.
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), CompareError>;
    /// Completes the output (index files); called once after the last frame.
    fn finish(&mut self) -> Result<(), CompareError> {
        Ok(())
    }
}

pub use crate::output::write_atomic;

/// The file name of frame `k`: `{stem}_{k:06}.{ext}` (zero-padded so that
/// viewers list the series in order).
pub fn frame_name(stem: &str, k: usize, ext: &str) -> String {
    format!("{stem}_{k:06}.{ext}")
}

#[cfg(test)]
pub(crate) mod testing {
    //! A small frame for the exporters' tests.
    use scene::{Snapshot, Vec2};

    /// Three disks with distinct values in every field; disk 1 absent
    /// (left through the outflow), so ids and rows differ.
    pub fn snapshot() -> Snapshot {
        Snapshot {
            time: 1.25e-3,
            id: vec![0, 2, 3],
            pos: vec![
                Vec2::new(1e-3, 2e-3),
                Vec2::new(-3.5e-3, 4.25e-3),
                Vec2::new(0.1, -0.2),
            ],
            vel: vec![
                Vec2::new(0.5, -1.5),
                Vec2::new(0.0, 2.0),
                Vec2::new(-1e-9, 3.0),
            ],
            spin: vec![10.0, -20.5, 0.125],
            radius: vec![5e-4, 4e-4, 6e-4],
            mass: vec![1e-3, 1e-3, 1e-3],
        }
    }

    /// Activity indexed by id (4 ids).
    pub const ACTIVITY: [u32; 4] = [3, 99, 0, 17];
    /// Collision counts indexed by id.
    pub const COLLISIONS: [u64; 4] = [12, 99, 1, 4_000_000_000];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "a temporary file was left behind");
        // A folder that does not exist: an error naming the temporary file.
        let e = write_atomic(&dir.path().join("no/b.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("b.txt.tmp"), "{e}");
    }

    #[test]
    fn run_flags_write_a_series_of_every_sample() {
        use clap::Parser;
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let cli = crate::cli::Cli::parse_from([
            "compare",
            "run",
            "pipe-fall",
            "--set",
            "n=30",
            "--set",
            "width=5.2",
            "--set",
            "t_end=1",
            "--set",
            "sample=0.5",
            "--quiet",
            "--vtk",
            "--dump",
            "--out",
            out.to_str().unwrap(),
        ]);
        let mut table = Vec::new();
        crate::cli::execute(cli, &mut table).unwrap();
        let pvd = std::fs::read_to_string(out.join("vtk/disks.pvd")).unwrap();
        let frames = pvd.matches("<DataSet ").count();
        // Samples at 0, 0.5 and 1 ms plus the Fig. 1 panel times
        // (2k + 1) / 9 ms, k = 0..4, the last of which is 1 ms: seven
        // frames, the same in both formats.
        assert_eq!(frames, 7, "{pvd}");
        let mut xyz: Vec<_> = std::fs::read_dir(out.join("xyz"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        xyz.sort();
        assert_eq!(xyz.len(), frames);
        let last =
            xyz::parse_frame(&std::fs::read_to_string(xyz.last().unwrap()).unwrap()).unwrap();
        assert_eq!(last.get("Time"), Some("1e-3"));
        let act = &last.numbers("activity").unwrap()[0];
        let coll = &last.numbers("collisions").unwrap()[0];
        assert_eq!(act.len(), 30);
        // The activity counts the collisions of the last window only.
        assert!(
            act.iter().zip(coll).all(|(a, c)| a <= c),
            "{act:?} {coll:?}"
        );
        assert!(coll.iter().sum::<f64>() > 0.0, "a dense pile collides");
        // Other scenarios have no frames: bad input.
        let cli = crate::cli::Cli::parse_from(["compare", "run", "free-fall", "--vtk", "--quiet"]);
        let e = crate::cli::execute(cli, &mut Vec::new()).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert_eq!(
            e.to_string(),
            "bad value 'free-fall' for parameter '--vtk': expected the pipe-fall scenario (the only one that writes frames)"
        );
    }

    #[test]
    fn frames_with_missing_counters_are_refused() {
        let s = testing::snapshot();
        let short = [0u32; 3];
        let f = Frame {
            snap: &s,
            activity: &short,
            collisions: &testing::COLLISIONS,
        };
        let e = f.check().unwrap_err();
        assert!(e.to_string().contains("disk id 3"), "{e}");
    }
}
