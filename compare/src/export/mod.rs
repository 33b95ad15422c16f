//! Frame exporters for the field's viewers: VTK XML PolyData with a `.pvd`
//! series for ParaView ([`vtk`]) and extended XYZ for OVITO ([`xyz`]).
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
use scene::Snapshot;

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
