//! Extended-XYZ output for OVITO and ASE: one file per frame,
//! `{stem}_{k:06}.xyz`, which OVITO opens as a sequence (it detects the
//! numbered series, or take `{stem}_*.xyz`) and `ase.io.read(path, ":")`
//! reads frame by frame.
//!
//! Format (extended XYZ, as read by OVITO's XYZ reader and ASE): line 1
//! the number of disks; line 2 `key=value` pairs, with
//! `Properties=name:type:columns:...` naming the columns (`S` string, `R`
//! real, `I` integer), `Time` the frame's time in s, `pbc` the periodic
//! directions and, when the series knows the run's domain
//! ([`XyzSeries::in_box`]), `Lattice` (the box's three edge vectors: the
//! domain's width and height, and the largest disk diameter out of the
//! plane, since a lattice may not be flat) and `Origin` (the domain's lower
//! corner, which OVITO reads and ASE keeps in `atoms.info`); then one line
//! per disk. Columns: `species` (`X`, the dummy element of ASE and of the
//! periodic table's tools, atomic number 0: one kind of disk that is no
//! element), `pos` (x, y, 0 in m),
//! `velo` (m/s), `radius` (m), `spin` (rad/s), `activity` (collisions in
//! the activity window), `collisions` (since t = 0) and `id` (scene
//! index). OVITO maps `pos`, `velo`, `radius` and `id` to its standard
//! Position, Velocity, Radius and Particle Identifier; `spin`, `activity`
//! and `collisions` become user properties for colour coding. Lengths are
//! in m, not the Å ASE assumes. A fresh series removes the frames
//! `{stem}_NNNNNN.xyz` an earlier run left in its folder, and nothing else
//! ([`super::remove_stale_frames`]); a resumed one removes those numbered
//! after its checkpoint. Each file is written atomically.

use super::{frame_name, remove_stale_frames, write_atomic, Boundary, Exporter, Frame};
use crate::error::CompareError;
use crate::output::create_dir;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The `Properties` of every frame.
pub const PROPERTIES: &str =
    "species:S:1:pos:R:3:velo:R:3:radius:R:1:spin:R:1:activity:I:1:collisions:I:1:id:I:1";

/// The species of every disk: ASE's dummy element.
pub const SPECIES: &str = "X";

/// Writes frames as numbered extended-XYZ files into a folder.
#[derive(Debug)]
pub struct XyzSeries {
    dir: PathBuf,
    stem: String,
    written: Vec<PathBuf>,
    /// The `Lattice=... Origin=...` pairs, when the box is known.
    cell: Option<String>,
    pbc: [bool; 2],
}

impl XyzSeries {
    /// A series in `dir` (created if needed) named `stem`; the frames of an
    /// earlier series of that name in `dir` are removed.
    pub fn create(dir: &Path, stem: &str) -> Result<Self, CompareError> {
        Self::resume(dir, stem, 0)
    }

    /// A series that goes on after `count` frames already written (a
    /// resumed run): the next frame gets number `count`; frames numbered
    /// from there on (written after the checkpoint) are removed.
    pub fn resume(dir: &Path, stem: &str, count: usize) -> Result<Self, CompareError> {
        create_dir(dir)?;
        remove_stale_frames(dir, stem, &["xyz"], count)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            written: (0..count)
                .map(|k| dir.join(frame_name(stem, k, "xyz")))
                .collect(),
            cell: None,
            pbc: [false; 2],
        })
    }

    /// The series with the run's box: every frame gets its `Lattice`,
    /// `Origin` and `pbc`.
    pub fn in_box(mut self, b: &Boundary) -> Self {
        let (min, size) = (b.domain.min, b.domain.size());
        self.cell = Some(format!(
            "Lattice=\"{:e} 0 0 0 {:e} 0 0 0 {:e}\" Origin=\"{:e} {:e} 0\"",
            size.x, size.y, b.thickness, min.x, min.y
        ));
        self.pbc = b.periodic;
        self
    }

    /// The files written so far, in order.
    pub fn frame_paths(&self) -> &[PathBuf] {
        &self.written
    }
}

/// The extended-XYZ text of one frame; `cell` the series' `Lattice` and
/// `Origin` pairs, `pbc` its periodic directions (x, y; never z).
pub fn xyz(frame: &Frame<'_>, cell: Option<&str>, pbc: [bool; 2]) -> String {
    let s = frame.snap;
    let mut out = String::with_capacity(120 * s.len() + 256);
    let _ = writeln!(out, "{}", s.len());
    if let Some(c) = cell {
        let _ = write!(out, "{c} ");
    }
    let tf = |p: bool| if p { 'T' } else { 'F' };
    let _ = writeln!(
        out,
        "Properties={PROPERTIES} Time={:e} pbc=\"{} {} F\"",
        s.time,
        tf(pbc[0]),
        tf(pbc[1])
    );
    for k in 0..s.len() {
        let i = s.id[k];
        let _ = writeln!(
            out,
            "{SPECIES} {:e} {:e} 0 {:e} {:e} 0 {:e} {:e} {} {} {}",
            s.pos[k].x,
            s.pos[k].y,
            s.vel[k].x,
            s.vel[k].y,
            s.radius[k],
            s.spin[k],
            frame.activity[i],
            frame.collisions[i],
            i
        );
    }
    out
}

impl Exporter for XyzSeries {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), CompareError> {
        frame.check()?;
        let path = self
            .dir
            .join(frame_name(&self.stem, self.written.len(), "xyz"));
        write_atomic(&path, xyz(frame, self.cell.as_deref(), self.pbc).as_bytes())?;
        self.written.push(path);
        Ok(())
    }
}

/// One extended-XYZ frame read back: the comment line's `key=value` pairs
/// and the columns by property name (one vector per column of a property:
/// `pos` has three).
#[derive(Debug, Clone, PartialEq)]
pub struct XyzFrame {
    /// `key=value` pairs of the comment line, quotes removed.
    pub info: Vec<(String, String)>,
    /// `(property, columns)`: each column holds one text value per disk.
    pub columns: Vec<(String, Vec<Vec<String>>)>,
}

impl XyzFrame {
    /// The numeric columns of `name`.
    pub fn numbers(&self, name: &str) -> Option<Vec<Vec<f64>>> {
        let (_, cols) = self.columns.iter().find(|(n, _)| n == name)?;
        cols.iter()
            .map(|c| c.iter().map(|v| v.parse().ok()).collect())
            .collect()
    }

    /// A comment-line value.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.info
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// Splits the comment line into `key=value` pairs (values may be quoted).
fn pairs(line: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = line.trim();
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].trim().to_string();
        let after = &rest[eq + 1..];
        let (value, next) = if let Some(q) = after.strip_prefix('"') {
            let end = q.find('"').unwrap_or(q.len());
            (q[..end].to_string(), q.get(end + 1..).unwrap_or(""))
        } else {
            let end = after.find(char::is_whitespace).unwrap_or(after.len());
            (after[..end].to_string(), &after[end..])
        };
        out.push((key, value));
        rest = next.trim_start();
    }
    out
}

/// Parses one extended-XYZ frame (the reading OVITO and ASE do, for the
/// files written here).
pub fn parse_frame(text: &str) -> Result<XyzFrame, CompareError> {
    let bad = |m: String| CompareError::Inconsistent(format!("extended XYZ: {m}"));
    let mut lines = text.lines();
    let n: usize = lines
        .next()
        .and_then(|l| l.trim().parse().ok())
        .ok_or_else(|| bad("first line is not a disk count".into()))?;
    let info = pairs(lines.next().ok_or_else(|| bad("no comment line".into()))?);
    let props = info
        .iter()
        .find(|(k, _)| k == "Properties")
        .ok_or_else(|| bad("no Properties on the comment line".into()))?
        .1
        .clone();
    let f: Vec<&str> = props.split(':').collect();
    if !f.len().is_multiple_of(3) {
        return Err(bad(format!(
            "Properties={props} is not name:type:count triples"
        )));
    }
    let mut columns = Vec::new();
    let mut width = 0;
    for t in f.chunks(3) {
        let c: usize = t[2]
            .parse()
            .map_err(|_| bad(format!("column count '{}' of {}", t[2], t[0])))?;
        columns.push((t[0].to_string(), vec![Vec::with_capacity(n); c]));
        width += c;
    }
    for k in 0..n {
        let line = lines
            .next()
            .ok_or_else(|| bad(format!("{n} disks announced, {k} found")))?;
        let v: Vec<&str> = line.split_whitespace().collect();
        if v.len() != width {
            return Err(bad(format!(
                "line {} has {} values, expected {width}",
                k + 3,
                v.len()
            )));
        }
        let mut at = 0;
        for (_, cols) in &mut columns {
            for c in cols.iter_mut() {
                c.push(v[at].to_string());
                at += 1;
            }
        }
    }
    Ok(XyzFrame { info, columns })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::testing::{snapshot, ACTIVITY, COLLISIONS};

    #[test]
    fn frames_parse_back_with_every_column() {
        let dir = tempfile::tempdir().unwrap();
        let mut series = XyzSeries::create(dir.path(), "disks").unwrap();
        let snap = snapshot();
        let f = Frame {
            snap: &snap,
            activity: &ACTIVITY,
            collisions: &COLLISIONS,
        };
        series.frame(&f).unwrap();
        series.frame(&f).unwrap();
        assert!(series.frame_paths()[1].ends_with("disks_000001.xyz"));
        let text = std::fs::read_to_string(&series.frame_paths()[0]).unwrap();
        let r = parse_frame(&text).unwrap();
        assert_eq!(r.get("Properties"), Some(PROPERTIES));
        assert_eq!(r.get("Time"), Some("1.25e-3"));
        assert_eq!(r.get("pbc"), Some("F F F"));
        let pos = r.numbers("pos").unwrap();
        // Values come back exactly: the text is the shortest round trip.
        assert_eq!(pos[0], snap.pos.iter().map(|p| p.x).collect::<Vec<_>>());
        assert_eq!(pos[1], snap.pos.iter().map(|p| p.y).collect::<Vec<_>>());
        assert_eq!(pos[2], [0.0; 3]);
        let velo = r.numbers("velo").unwrap();
        assert_eq!(velo[0], snap.vel.iter().map(|v| v.x).collect::<Vec<_>>());
        assert_eq!(velo[1], snap.vel.iter().map(|v| v.y).collect::<Vec<_>>());
        assert_eq!(r.numbers("radius").unwrap()[0], snap.radius);
        assert_eq!(r.numbers("spin").unwrap()[0], snap.spin);
        assert_eq!(r.numbers("activity").unwrap()[0], [3.0, 0.0, 17.0]);
        assert_eq!(r.numbers("collisions").unwrap()[0], [12.0, 1.0, 4e9]);
        assert_eq!(r.numbers("id").unwrap()[0], [0.0, 2.0, 3.0]);
        assert_eq!(r.columns[0].1[0], ["X", "X", "X"]);
        // No box given: no lattice.
        assert_eq!(r.get("Lattice"), None);
    }

    #[test]
    fn a_series_in_a_box_gives_every_frame_its_lattice() {
        let dir = tempfile::tempdir().unwrap();
        let mut scene = scene::Scene::new(scene::Rect::new(
            scene::Vec2::new(0.0, -0.0125),
            scene::Vec2::new(0.0202, 0.5),
        ));
        scene.periodic.x = true;
        scene.disks = vec![scene::Disk::with_density(
            scene::Vec2::new(0.01, 0.01),
            6e-4,
            2500.0,
        )];
        let mut series = XyzSeries::create(dir.path(), "disks")
            .unwrap()
            .in_box(&Boundary::of(&scene));
        let snap = snapshot();
        series
            .frame(&Frame {
                snap: &snap,
                activity: &ACTIVITY,
                collisions: &COLLISIONS,
            })
            .unwrap();
        let r = parse_frame(&std::fs::read_to_string(&series.frame_paths()[0]).unwrap()).unwrap();
        // Width, height (0.5 + 0.0125) and the largest diameter out of plane.
        assert_eq!(
            r.get("Lattice"),
            Some("2.02e-2 0 0 0 5.125e-1 0 0 0 1.2e-3")
        );
        assert_eq!(r.get("Origin"), Some("0e0 -1.25e-2 0"));
        assert_eq!(r.get("pbc"), Some("T F F"));
        assert_eq!(r.get("Time"), Some("1.25e-3"));
    }

    #[test]
    fn a_new_series_removes_the_frames_of_an_earlier_run_and_only_those() {
        let dir = tempfile::tempdir().unwrap();
        for n in [
            "disks_000000.xyz",
            "disks_000005.xyz",
            "mine.xyz",
            "disks_5.xyz",
        ] {
            std::fs::write(dir.path().join(n), "x").unwrap();
        }
        XyzSeries::resume(dir.path(), "disks", 1).unwrap();
        assert!(dir.path().join("disks_000000.xyz").exists());
        assert!(!dir.path().join("disks_000005.xyz").exists());
        XyzSeries::create(dir.path(), "disks").unwrap();
        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(left, ["disks_5.xyz", "mine.xyz"]);
    }

    #[test]
    fn truncated_or_malformed_frames_are_refused() {
        let snap = snapshot();
        let f = Frame {
            snap: &snap,
            activity: &ACTIVITY,
            collisions: &COLLISIONS,
        };
        let text = xyz(&f, None, [false; 2]);
        let cut: String = text.lines().take(4).map(|l| format!("{l}\n")).collect();
        let e = parse_frame(&cut).unwrap_err();
        assert!(e.to_string().contains("3 disks announced, 2 found"), "{e}");
        assert!(parse_frame("x\n").is_err());
        assert!(parse_frame("1\nTime=0\nX 0\n").is_err());
    }
}
