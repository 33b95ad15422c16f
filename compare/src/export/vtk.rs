//! VTK output for ParaView: one XML PolyData file (`.vtp`, ASCII) per frame
//! and a `.pvd` collection that lists the frames with their times.
//!
//! Format: the VTK XML file formats (VTK User's Guide, "VTK File Formats",
//! XML PolyData and the ParaView data collection). Each disk is a point at
//! `(x, y, 0)` with a vertex cell, so ParaView shows the points at once and
//! the Glyph filter (a 2-D disk or a sphere scaled by `radius`, factor 2 for
//! the diameter) draws them. Point data, per disk: `radius` (m), `velocity`
//! (m/s, three components, z = 0), `spin` (rad/s), `activity` (collisions
//! in the activity window), `collisions` (since t = 0) and `id` (scene
//! index). Numbers are written in the shortest form that reads back to the
//! same `f64`.
//!
//! Every frame file is written atomically, and so is the `.pvd`, rewritten
//! after each frame: an interrupted run leaves a series that opens, up to
//! the last complete frame.

use super::{frame_name, write_atomic, Exporter, Frame};
use crate::error::CompareError;
use crate::output::create_dir;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes a frame series into a folder: `{stem}_{k:06}.vtp` and
/// `{stem}.pvd`.
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    stem: String,
    /// `(time s, file name)` of the frames written.
    frames: Vec<(f64, String)>,
}

impl VtkSeries {
    /// A series in `dir` (created if needed) named `stem`.
    pub fn create(dir: &Path, stem: &str) -> Result<Self, CompareError> {
        create_dir(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            frames: Vec::new(),
        })
    }

    /// A series that goes on after `times.len()` frames already written
    /// (a resumed run): frame `k` was written at `times[k]` s under its
    /// [`frame_name`]. The next frame gets number `times.len()`.
    pub fn resume(dir: &Path, stem: &str, times: &[f64]) -> Result<Self, CompareError> {
        let mut s = Self::create(dir, stem)?;
        s.frames = times
            .iter()
            .enumerate()
            .map(|(k, &t)| (t, frame_name(stem, k, "vtp")))
            .collect();
        Ok(s)
    }

    /// The `.pvd` file of the series.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.stem))
    }

    /// The frame files written so far, in order.
    pub fn frame_paths(&self) -> Vec<PathBuf> {
        self.frames.iter().map(|(_, f)| self.dir.join(f)).collect()
    }

    fn write_pvd(&self) -> Result<(), CompareError> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, f) in &self.frames {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        write_atomic(&self.pvd_path(), s.as_bytes())
    }
}

/// A `<DataArray>` of ASCII values.
fn array<T: std::fmt::Display>(
    s: &mut String,
    indent: &str,
    ty: &str,
    name: Option<&str>,
    components: usize,
    values: impl Iterator<Item = T>,
) {
    let _ = write!(s, "{indent}<DataArray type=\"{ty}\"");
    if let Some(n) = name {
        let _ = write!(s, " Name=\"{n}\"");
    }
    if components > 1 {
        let _ = write!(s, " NumberOfComponents=\"{components}\"");
    }
    s.push_str(" format=\"ascii\">\n");
    s.push_str(indent);
    s.push_str("  ");
    for (k, v) in values.enumerate() {
        if k > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{v}");
    }
    s.push('\n');
    s.push_str(indent);
    s.push_str("</DataArray>\n");
}

/// Shortest round-trip text of a number (`{:e}` of Rust: `1.25e-3`).
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:e}", self.0)
    }
}

/// The `.vtp` text of one frame.
pub fn polydata(frame: &Frame<'_>) -> String {
    let snap = frame.snap;
    let n = snap.len();
    let mut s = String::with_capacity(200 * n + 1024);
    s.push_str(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n",
    );
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str("      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    let ind = "        ";
    array(
        &mut s,
        ind,
        "Float64",
        Some("radius"),
        1,
        snap.radius.iter().map(|&r| Num(r)),
    );
    array(
        &mut s,
        ind,
        "Float64",
        Some("velocity"),
        3,
        snap.vel.iter().flat_map(|v| [Num(v.x), Num(v.y), Num(0.0)]),
    );
    array(
        &mut s,
        ind,
        "Float64",
        Some("spin"),
        1,
        snap.spin.iter().map(|&w| Num(w)),
    );
    array(
        &mut s,
        ind,
        "Int32",
        Some("activity"),
        1,
        snap.id.iter().map(|&i| frame.activity[i]),
    );
    array(
        &mut s,
        ind,
        "Int64",
        Some("collisions"),
        1,
        snap.id.iter().map(|&i| frame.collisions[i]),
    );
    array(&mut s, ind, "Int64", Some("id"), 1, snap.id.iter());
    s.push_str("      </PointData>\n      <Points>\n");
    array(
        &mut s,
        ind,
        "Float64",
        None,
        3,
        snap.pos.iter().flat_map(|p| [Num(p.x), Num(p.y), Num(0.0)]),
    );
    s.push_str("      </Points>\n      <Verts>\n");
    array(&mut s, ind, "Int64", Some("connectivity"), 1, 0..n);
    array(&mut s, ind, "Int64", Some("offsets"), 1, 1..=n);
    s.push_str("      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    s
}

impl Exporter for VtkSeries {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), CompareError> {
        frame.check()?;
        let name = frame_name(&self.stem, self.frames.len(), "vtp");
        write_atomic(&self.dir.join(&name), polydata(frame).as_bytes())?;
        self.frames.push((frame.snap.time, name));
        self.write_pvd()
    }

    fn finish(&mut self) -> Result<(), CompareError> {
        self.write_pvd()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::testing::{snapshot, ACTIVITY, COLLISIONS};
    use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, VertexNumbers};

    fn f64s(b: &IOBuffer) -> Vec<f64> {
        b.clone().cast_into::<f64>().expect("numbers")
    }

    /// Points, vertex cells and named point arrays of a `.vtp` file.
    type ReadBack = (Vec<f64>, Option<VertexNumbers>, Vec<(String, Vec<f64>)>);

    /// The point arrays of a `.vtp` file read back with vtkio, by name.
    fn read_back(path: &Path) -> ReadBack {
        let vtk = vtkio::Vtk::import(path).expect("vtkio parses the file");
        let DataSet::PolyData { pieces, .. } = vtk.data else {
            panic!("not PolyData");
        };
        assert_eq!(pieces.len(), 1);
        let Piece::Inline(p) = &pieces[0] else {
            panic!("piece not inline");
        };
        let arrays = p
            .data
            .point
            .iter()
            .map(|a| match a {
                Attribute::DataArray(d) => (d.name.clone(), f64s(&d.data)),
                other => panic!("unexpected attribute {other:?}"),
            })
            .collect();
        (f64s(&p.points), p.verts.clone(), arrays)
    }

    #[test]
    fn frames_read_back_with_vtkio_and_the_series_lists_them() {
        let dir = tempfile::tempdir().unwrap();
        let mut series = VtkSeries::create(&dir.path().join("vtk"), "disks").unwrap();
        let mut snap = snapshot();
        for k in 0..2 {
            snap.time = 1e-3 * k as f64;
            let f = Frame {
                snap: &snap,
                activity: &ACTIVITY,
                collisions: &COLLISIONS,
            };
            series.frame(&f).unwrap();
        }
        series.finish().unwrap();
        let paths = series.frame_paths();
        assert_eq!(paths.len(), 2);
        assert!(paths[1].ends_with("disks_000001.vtp"), "{paths:?}");

        let (points, verts, arrays) = read_back(&paths[1]);
        // Values come back exactly: the text is the shortest round trip.
        let want_points: Vec<f64> = snap.pos.iter().flat_map(|p| [p.x, p.y, 0.0]).collect();
        assert_eq!(points, want_points);
        match verts {
            Some(VertexNumbers::XML {
                connectivity,
                offsets,
            }) => {
                assert_eq!(connectivity, [0, 1, 2]);
                assert_eq!(offsets, [1, 2, 3]);
            }
            other => panic!("verts {other:?}"),
        }
        let get = |name: &str| {
            arrays
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("no array {name}"))
                .1
                .clone()
        };
        assert_eq!(get("radius"), snap.radius);
        let vel: Vec<f64> = snap.vel.iter().flat_map(|v| [v.x, v.y, 0.0]).collect();
        assert_eq!(get("velocity"), vel);
        assert_eq!(get("spin"), snap.spin);
        // Counters are indexed by id: ids 0, 2, 3 (disk 1 has left).
        assert_eq!(get("activity"), [3.0, 0.0, 17.0]);
        assert_eq!(get("collisions"), [12.0, 1.0, 4e9]);
        assert_eq!(get("id"), [0.0, 2.0, 3.0]);

        let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
        assert!(pvd.contains("type=\"Collection\""), "{pvd}");
        assert!(
            pvd.contains("timestep=\"0e0\" group=\"\" part=\"0\" file=\"disks_000000.vtp\""),
            "{pvd}"
        );
        assert!(pvd.contains("timestep=\"1e-3\""), "{pvd}");
        assert_eq!(pvd.matches("<DataSet ").count(), 2);
        // No temporary file is left behind.
        for e in std::fs::read_dir(dir.path().join("vtk")).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.ends_with(".tmp"), "{name}");
        }
    }

    #[test]
    fn an_empty_frame_has_zero_points_and_empty_arrays() {
        // A pipe every disk has left. vtkio 0.6 cannot read empty ASCII
        // arrays (it indexes the first text node, which is absent), so this
        // frame is checked as text: VTK's own reader takes NumberOfPoints
        // = 0 with empty arrays.
        let dir = tempfile::tempdir().unwrap();
        let mut series = VtkSeries::create(dir.path(), "empty").unwrap();
        let snap = scene::Snapshot::default();
        series
            .frame(&Frame {
                snap: &snap,
                activity: &[],
                collisions: &[],
            })
            .unwrap();
        let text = std::fs::read_to_string(&series.frame_paths()[0]).unwrap();
        assert!(
            text.contains("NumberOfPoints=\"0\" NumberOfVerts=\"0\""),
            "{text}"
        );
        // Nine arrays (six of point data, the points, connectivity and
        // offsets), every one without values.
        assert_eq!(text.matches("<DataArray ").count(), 9, "{text}");
        for block in text.split("format=\"ascii\">").skip(1) {
            let body = block.split("</DataArray>").next().unwrap();
            assert!(body.trim().is_empty(), "{body}");
        }
    }
}
