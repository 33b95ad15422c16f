//! VTK output for ParaView, pyvista and meshio: one XML unstructured grid
//! (`.vtu`, binary) per frame, a `.pvd` collection that lists the frames
//! with their times, and the run's fixed geometry in `walls.vtu` (the walls
//! as line cells) and `wall_disks.vtu` (the rough walls' immobile disks),
//! written once.
//!
//! Format: the VTK XML file formats (VTK User's Guide, "VTK File Formats",
//! UnstructuredGrid and the ParaView data collection), written through the
//! `vtkio` crate with base64 binary arrays (`format="binary"`, little
//! endian). `.vtu` rather than PolyData's `.vtp` because meshio reads only
//! the former; ParaView, VTK and pyvista read both. Each disk is a point at
//! `(x, y, 0)` with a vertex cell, so ParaView shows the points at once and
//! the Glyph filter (a 2-D disk or a sphere scaled by `radius`, factor 2 for
//! the diameter) draws them. Point data, per disk: `radius` (m), `velocity`
//! (m/s, three components, z = 0), `spin` (rad/s), `activity` (collisions
//! in the activity window), `collisions` (since t = 0) and `id` (scene
//! index). Every frame carries its time (s) as the field array `TimeValue`,
//! the name ParaView and pyvista read, so a single frame opened alone still
//! says when it is.
//!
//! A fresh series removes the frames `{stem}_NNNNNN.vtu` (and `.vtp`, the
//! earlier format) an earlier run left in its folder, and nothing else
//! ([`super::remove_stale_frames`]); a resumed one removes those numbered
//! after its checkpoint. Every file is written atomically, and so is the
//! `.pvd`, rewritten after each frame: an interrupted run leaves a series
//! that opens, up to the last complete frame.

use super::{frame_name, remove_stale_frames, write_atomic, Boundary, Exporter, Frame};
use crate::error::CompareError;
use crate::output::create_dir;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

/// Frame file extensions a fresh series clears (`vtp`: the format before).
const FRAME_EXTS: &[&str] = &["vtu", "vtp"];

/// Writes a frame series into a folder: `{stem}_{k:06}.vtu` and
/// `{stem}.pvd`.
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    stem: String,
    /// `(time s, file name)` of the frames written.
    frames: Vec<(f64, String)>,
}

impl VtkSeries {
    /// A series in `dir` (created if needed) named `stem`; the frames of an
    /// earlier series of that name in `dir` are removed.
    pub fn create(dir: &Path, stem: &str) -> Result<Self, CompareError> {
        Self::resume(dir, stem, &[])
    }

    /// A series that goes on after `times.len()` frames already written
    /// (a resumed run): frame `k` was written at `times[k]` s under its
    /// [`frame_name`]. The next frame gets number `times.len()`; frames
    /// numbered from there on (written after the checkpoint) are removed.
    pub fn resume(dir: &Path, stem: &str, times: &[f64]) -> Result<Self, CompareError> {
        create_dir(dir)?;
        remove_stale_frames(dir, stem, FRAME_EXTS, times.len())?;
        Ok(Self {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            frames: times
                .iter()
                .enumerate()
                .map(|(k, &t)| (t, frame_name(stem, k, "vtu")))
                .collect(),
        })
    }

    /// Writes the run's fixed geometry beside the series: `walls.vtu` (one
    /// line cell per wall, cell data `wall` = its index) and, with rough
    /// walls, `wall_disks.vtu` (points with `radius` and `wall`).
    pub fn write_boundary(&self, b: &Boundary) -> Result<(), CompareError> {
        let points: Vec<f64> = b
            .walls
            .iter()
            .flat_map(|(_, p, q)| [p.x, p.y, 0.0, q.x, q.y, 0.0])
            .collect();
        let n = b.walls.len() as u64;
        let walls = UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells: Cells {
                cell_verts: VertexNumbers::XML {
                    connectivity: (0..2 * n).collect(),
                    offsets: (1..=n).map(|k| 2 * k).collect(),
                },
                types: vec![CellType::Line; b.walls.len()],
            },
            data: Attributes {
                point: Vec::new(),
                cell: vec![scalars("wall", IOBuffer::I64((0..n as i64).collect()))],
            },
        };
        write_atomic(
            &self.dir.join("walls.vtu"),
            grid_xml(walls, None)?.as_bytes(),
        )?;
        let path = self.dir.join("wall_disks.vtu");
        if b.wall_disks.is_empty() {
            // A flat-walled run into a folder a rough-walled one used.
            return match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    Err(CompareError::io(&path, e))
                }
                _ => Ok(()),
            };
        }
        let disks = vertices(
            b.wall_disks.iter().map(|(p, ..)| *p),
            vec![
                scalars(
                    "radius",
                    IOBuffer::F64(b.wall_disks.iter().map(|w| w.1).collect()),
                ),
                scalars(
                    "wall",
                    IOBuffer::I64(b.wall_disks.iter().map(|w| w.2 as i64).collect()),
                ),
            ],
        );
        write_atomic(&path, grid_xml(disks, None)?.as_bytes())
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

/// A named one-component array.
fn scalars(name: &str, data: IOBuffer) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Scalars {
            num_comp: 1,
            lookup_table: None,
        },
        data,
    })
}

/// Points at `(x, y, 0)`, one vertex cell each, with point data `point`.
fn vertices(
    pos: impl Iterator<Item = scene::Vec2>,
    point: Vec<Attribute>,
) -> UnstructuredGridPiece {
    let points: Vec<f64> = pos.flat_map(|p| [p.x, p.y, 0.0]).collect();
    let n = (points.len() / 3) as u64;
    UnstructuredGridPiece {
        points: IOBuffer::F64(points),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..n).collect(),
                offsets: (1..=n).collect(),
            },
            types: vec![CellType::Vertex; n as usize],
        },
        data: Attributes {
            point,
            cell: Vec::new(),
        },
    }
}

/// The XML text of one unstructured grid, with the field array `TimeValue`
/// when `time` is given. vtkio's model has no XML field data, so the
/// `<FieldData>` element is put in front of the piece in the text it wrote.
fn grid_xml(piece: UnstructuredGridPiece, time: Option<f64>) -> Result<String, CompareError> {
    let vtk = Vtk {
        version: Version::new((1, 0)),
        byte_order: ByteOrder::LittleEndian,
        title: String::new(),
        file_path: None,
        data: DataSet::inline(piece),
    };
    let bad = |e: String| CompareError::Inconsistent(format!("VTK frame: {e}"));
    let mut text = vtkio::xml::VTKFile::try_from(vtk)
        .map_err(|e| bad(e.to_string()))?
        .to_string();
    if let Some(t) = time {
        let at = text
            .find("<Piece")
            .ok_or_else(|| bad("vtkio wrote no <Piece>".into()))?;
        text.insert_str(
            at,
            &format!(
                "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{t:e}</DataArray></FieldData>"
            ),
        );
    }
    Ok(text)
}

/// The `.vtu` text of one frame.
pub fn frame_xml(frame: &Frame<'_>) -> Result<String, CompareError> {
    let snap = frame.snap;
    let velocity = DataArray {
        name: "velocity".into(),
        elem: ElementType::Vectors,
        data: IOBuffer::F64(snap.vel.iter().flat_map(|v| [v.x, v.y, 0.0]).collect()),
    };
    let point = vec![
        scalars("radius", IOBuffer::F64(snap.radius.clone())),
        Attribute::DataArray(velocity),
        scalars("spin", IOBuffer::F64(snap.spin.clone())),
        scalars(
            "activity",
            IOBuffer::U32(snap.id.iter().map(|&i| frame.activity[i]).collect()),
        ),
        scalars(
            "collisions",
            IOBuffer::U64(snap.id.iter().map(|&i| frame.collisions[i]).collect()),
        ),
        scalars(
            "id",
            IOBuffer::U64(snap.id.iter().map(|&i| i as u64).collect()),
        ),
    ];
    grid_xml(vertices(snap.pos.iter().copied(), point), Some(snap.time))
}

impl Exporter for VtkSeries {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), CompareError> {
        frame.check()?;
        let name = frame_name(&self.stem, self.frames.len(), "vtu");
        write_atomic(&self.dir.join(&name), frame_xml(frame)?.as_bytes())?;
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
    use vtkio::model::Piece;

    fn f64s(b: &IOBuffer) -> Vec<f64> {
        b.clone().cast_into::<f64>().expect("numbers")
    }

    /// The time of a frame's `TimeValue` field array.
    fn time_value(text: &str) -> f64 {
        let at = text.find("Name=\"TimeValue\"").expect("a TimeValue");
        let body = &text[at..];
        let start = body.find('>').unwrap() + 1;
        let end = body.find("</DataArray>").unwrap();
        body[start..end].trim().parse().unwrap()
    }

    /// Points, cells and named point and cell arrays of a `.vtu` file
    /// read back with vtkio (which skips the field data).
    struct ReadBack {
        points: Vec<f64>,
        cells: Cells,
        point: Vec<(String, Vec<f64>)>,
        cell: Vec<(String, Vec<f64>)>,
    }

    fn read_back(path: &Path) -> ReadBack {
        let vtk = Vtk::import(path).expect("vtkio parses the file");
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
            panic!("not an unstructured grid");
        };
        assert_eq!(pieces.len(), 1);
        let Piece::Inline(p) = &pieces[0] else {
            panic!("piece not inline");
        };
        let named = |a: &[Attribute]| {
            a.iter()
                .map(|a| match a {
                    Attribute::DataArray(d) => (d.name.clone(), f64s(&d.data)),
                    other => panic!("unexpected attribute {other:?}"),
                })
                .collect()
        };
        ReadBack {
            points: f64s(&p.points),
            cells: p.cells.clone(),
            point: named(&p.data.point),
            cell: named(&p.data.cell),
        }
    }

    fn get(arrays: &[(String, Vec<f64>)], name: &str) -> Vec<f64> {
        arrays
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no array {name}"))
            .1
            .clone()
    }

    #[test]
    fn frames_are_binary_carry_their_time_and_read_back_with_vtkio() {
        let dir = tempfile::tempdir().unwrap();
        let mut series = VtkSeries::create(&dir.path().join("vtk"), "disks").unwrap();
        let mut snap = snapshot();
        for k in 0..2 {
            snap.time = 1e-3 * k as f64 + 2.5e-4;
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
        assert!(paths[1].ends_with("disks_000001.vtu"), "{paths:?}");

        let text = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(text.contains("type=\"UnstructuredGrid\""), "{text}");
        // Binary arrays; the one ASCII value is the time.
        assert_eq!(text.matches("format=\"ascii\"").count(), 1, "{text}");
        assert!(text.matches("format=\"binary\"").count() >= 9, "{text}");
        assert_eq!(time_value(&text), 1.25e-3);

        let r = read_back(&paths[1]);
        // Values come back exactly: binary f64.
        let want_points: Vec<f64> = snap.pos.iter().flat_map(|p| [p.x, p.y, 0.0]).collect();
        assert_eq!(r.points, want_points);
        assert_eq!(r.cells.types, [CellType::Vertex; 3]);
        match r.cells.cell_verts {
            VertexNumbers::XML {
                connectivity,
                offsets,
            } => {
                assert_eq!(connectivity, [0, 1, 2]);
                assert_eq!(offsets, [1, 2, 3]);
            }
            other => panic!("verts {other:?}"),
        }
        assert_eq!(get(&r.point, "radius"), snap.radius);
        let vel: Vec<f64> = snap.vel.iter().flat_map(|v| [v.x, v.y, 0.0]).collect();
        assert_eq!(get(&r.point, "velocity"), vel);
        assert_eq!(get(&r.point, "spin"), snap.spin);
        // Counters are indexed by id: ids 0, 2, 3 (disk 1 has left).
        assert_eq!(get(&r.point, "activity"), [3.0, 0.0, 17.0]);
        assert_eq!(get(&r.point, "collisions"), [12.0, 1.0, 4e9]);
        assert_eq!(get(&r.point, "id"), [0.0, 2.0, 3.0]);

        let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
        assert!(pvd.contains("type=\"Collection\""), "{pvd}");
        assert!(
            pvd.contains("timestep=\"2.5e-4\" group=\"\" part=\"0\" file=\"disks_000000.vtu\""),
            "{pvd}"
        );
        assert!(pvd.contains("timestep=\"1.25e-3\""), "{pvd}");
        assert_eq!(pvd.matches("<DataSet ").count(), 2);
        // No temporary file is left behind.
        for e in std::fs::read_dir(dir.path().join("vtk")).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.ends_with(".tmp"), "{name}");
        }
    }

    #[test]
    fn an_empty_frame_has_zero_points() {
        // A pipe every disk has left: zero points and cells, still a frame
        // that reads back and carries its time.
        let dir = tempfile::tempdir().unwrap();
        let mut series = VtkSeries::create(dir.path(), "empty").unwrap();
        let snap = scene::Snapshot {
            time: 0.5,
            ..Default::default()
        };
        series
            .frame(&Frame {
                snap: &snap,
                activity: &[],
                collisions: &[],
            })
            .unwrap();
        let path = &series.frame_paths()[0];
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.contains("NumberOfPoints=\"0\""), "{text}");
        assert_eq!(time_value(&text), 0.5);
        let r = read_back(path);
        assert!(r.points.is_empty() && r.cells.types.is_empty());
        assert!(get(&r.point, "radius").is_empty());
    }

    #[test]
    fn walls_and_wall_disks_are_their_own_files() {
        let dir = tempfile::tempdir().unwrap();
        let series = VtkSeries::create(dir.path(), "disks").unwrap();
        let mut scene = scene::Scene::new(scene::Rect::new(
            scene::Vec2::new(0.0, -1.0),
            scene::Vec2::new(2.0, 3.0),
        ));
        let m = scene::Material::default();
        scene.add_wall(scene::Wall::vertical("left", 0.0, true, m));
        scene.add_wall(scene::Wall::vertical("right", 2.0, false, m));
        scene.add_wall(scene::Wall::floor("bottom", 0.0, m));
        scene.wall_disks = vec![scene::WallDisk::new(scene::Vec2::new(-0.1, 0.5), 0.2, 0)];
        let b = Boundary::of(&scene);
        series.write_boundary(&b).unwrap();
        let w = read_back(&dir.path().join("walls.vtu"));
        assert_eq!(w.cells.types, [CellType::Line; 3]);
        assert_eq!(get(&w.cell, "wall"), [0.0, 1.0, 2.0]);
        // Each wall spans the domain: x = 0 and x = 2 from y = -1 to 3, the
        // floor y = 0 from x = 0 to 2 (ends in either order).
        let seg = |k: usize| {
            let p = &w.points[6 * k..6 * k + 6];
            let (a, b) = ((p[0], p[1]), (p[3], p[4]));
            if a <= b {
                (a, b)
            } else {
                (b, a)
            }
        };
        assert_eq!(seg(0), ((0.0, -1.0), (0.0, 3.0)));
        assert_eq!(seg(1), ((2.0, -1.0), (2.0, 3.0)));
        assert_eq!(seg(2), ((0.0, 0.0), (2.0, 0.0)));
        let d = read_back(&dir.path().join("wall_disks.vtu"));
        assert_eq!(d.points, [-0.1, 0.5, 0.0]);
        assert_eq!(get(&d.point, "radius"), [0.2]);
        assert_eq!(get(&d.point, "wall"), [0.0]);
        // A flat-walled run into the same folder removes the rough walls'
        // disks of the earlier one.
        scene.wall_disks.clear();
        series.write_boundary(&Boundary::of(&scene)).unwrap();
        assert!(!dir.path().join("wall_disks.vtu").exists());
    }

    #[test]
    fn a_new_series_removes_the_frames_of_an_earlier_run_and_only_those() {
        let dir = tempfile::tempdir().unwrap();
        let keep = [
            "notes.txt",
            "disks_1.vtu",
            "disks_000001.vtu.bak",
            "other_000003.vtu",
        ];
        let stale = ["disks_000000.vtp", "disks_000003.vtu", "disks_000007.vtu"];
        for n in keep.iter().chain(&stale) {
            std::fs::write(dir.path().join(n), "x").unwrap();
        }
        // Resumed after two frames: frames 0 and 1 stay, 3 and 7 go.
        std::fs::write(dir.path().join("disks_000001.vtu"), "x").unwrap();
        VtkSeries::resume(dir.path(), "disks", &[0.0, 1e-3]).unwrap();
        assert!(dir.path().join("disks_000000.vtp").exists());
        assert!(dir.path().join("disks_000001.vtu").exists());
        assert!(!dir.path().join("disks_000003.vtu").exists());
        // A fresh series: every numbered frame goes, nothing else.
        VtkSeries::create(dir.path(), "disks").unwrap();
        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        let mut want: Vec<String> = keep.iter().map(|s| s.to_string()).collect();
        want.sort();
        assert_eq!(left, want);
    }
}
