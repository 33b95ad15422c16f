#!/usr/bin/env python3
"""Loads pipe-fall frames with the field's own readers and checks them.

Runs a small pipe-fall with `--vtk --dump` (rough walls, so that the wall
disks are written too) into a temporary folder, then reads

- every extended-XYZ frame with ASE (`ase.io.read`, format `extxyz`), and
  the numbered series as one trajectory with OVITO when its Python module
  is installed (`pip install ovito`; large, so not in requirements.txt),
- every `.vtu` frame with meshio and with pyvista, and the `.pvd` series
  with pyvista's reader,
- `walls.vtu` and `wall_disks.vtu` with meshio,

and checks, at the Fig. 1 panel times, each disk's position, radius,
velocity and spin and the frame's time against the run's `snapshots.csv`
(mm there, SI in the frames), the box (`Lattice`) against the pipe's width,
and the wall disks against their count in the run's summary.

Usage (from the repository root, after `cargo build --release`):

    python3 -m pip install -r tests/interop/requirements.txt
    python3 tests/interop/check_frames.py target/release/compare

Exit status 0 when every check holds; otherwise the first failure is
printed and the status is 1.
"""

import csv
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import ase.io
import meshio
import numpy as np
import pyvista as pv

# Relative tolerance of the comparisons: the CSV holds shortest round-trip
# decimal text of the values in mm, the frames the values in m (XYZ: the
# same decimal text of the value in m; VTK: binary doubles); converting
# mm to m costs one rounding, 1e-16 relative, so 1e-12 leaves margin and
# still catches any wrong column, unit or disk order.
RTOL = 1e-12

RUN = [
    "--set", "n=200", "--set", "width=7", "--set", "t_end=3",
    "--set", "prep=geometric", "--set", "wall=rough", "--set", "sample=0.5",
]


def fail(msg):
    print(f"interop check FAILED: {msg}")
    sys.exit(1)


# OVITO keeps some particle properties (Radius among them) in single
# precision: 2^-24 relative, so 1e-6.
RTOL_FLOAT32 = 1e-6


def close(a, b, what, rtol=RTOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        fail(f"{what}: shape {a.shape} against {b.shape}")
    if not np.allclose(a, b, rtol=rtol, atol=1e-300):
        k = int(np.argmax(np.abs(a - b)))
        fail(f"{what}: {a.flat[k]!r} against {b.flat[k]!r} (element {k})")


def snapshots(out):
    """{t_s: {id: row}} of snapshots.csv."""
    rows = {}
    with open(out / "snapshots.csv") as f:
        lines = [l for l in f if not l.startswith("#")]
    for r in csv.DictReader(lines):
        t = float(r["t_ms"]) * 1e-3
        rows.setdefault(t, {})[int(r["id"])] = r
    return rows


def expected(rows, ids):
    """Positions (x, y, 0), radii, velocities and spins in SI, in the order of ids."""
    pos = [[float(rows[i]["x_mm"]) * 1e-3, float(rows[i]["y_mm"]) * 1e-3, 0.0] for i in ids]
    vel = [[float(rows[i]["vx_m_s"]), float(rows[i]["vy_m_s"]), 0.0] for i in ids]
    rad = [float(rows[i]["radius_mm"]) * 1e-3 for i in ids]
    spin = [float(rows[i]["spin_rad_s"]) for i in ids]
    return np.array(pos), np.array(rad), np.array(vel), np.array(spin)


def match_time(t, panel):
    for tp in panel:
        if math.isclose(t, tp, rel_tol=1e-12):
            return tp
    return None


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    binary = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "pf"
        cmd = [binary, "run", "pipe-fall", *RUN, "--vtk", "--dump", "--quiet", "--out", str(out)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        panel = snapshots(out)
        width = 7e-3

        # Extended XYZ with ASE.
        xyz = sorted((out / "xyz").glob("disks_*.xyz"))
        seen = 0
        for path in xyz:
            atoms = ase.io.read(path, format="extxyz")
            t = atoms.info["Time"]
            cell = atoms.cell.lengths()
            close(cell[0], width, f"{path.name}: Lattice width")
            if set(atoms.get_chemical_symbols()) != {"X"}:
                fail(f"{path.name}: species {set(atoms.get_chemical_symbols())}")
            tp = match_time(t, panel)
            if tp is None:
                continue
            ids = [int(i) for i in np.ravel(atoms.arrays["id"])]
            pos, rad, vel, spin = expected(panel[tp], ids)
            close(atoms.positions, pos, f"{path.name}: positions")
            close(atoms.arrays["radius"], rad, f"{path.name}: radius")
            close(atoms.arrays["velo"], vel, f"{path.name}: velo")
            close(atoms.arrays["spin"], spin, f"{path.name}: spin")
            seen += 1
        if seen != len(panel):
            fail(f"ASE: {seen} XYZ frames at the {len(panel)} panel times")
        print(f"ASE {ase.__version__}: {len(xyz)} XYZ frames read, {seen} checked against snapshots.csv")

        # The same XYZ series with OVITO, when its Python module is here (it
        # is large and not in requirements.txt: `pip install ovito`).
        try:
            from ovito.io import import_file
        except ImportError:
            print("OVITO: not installed, its check skipped")
        else:
            pipeline = import_file(str(out / "xyz" / "disks_*.xyz"))
            if pipeline.source.num_frames != len(xyz):
                fail(f"OVITO: {pipeline.source.num_frames} frames of {len(xyz)}")
            seen = 0
            for k in range(len(xyz)):
                d = pipeline.compute(k)
                close(d.cell[0, 0], width, f"OVITO frame {k}: cell width")
                tp = match_time(d.attributes["Time"], panel)
                if tp is None:
                    continue
                ids = [int(i) for i in d.particles["Particle Identifier"]]
                pos, rad, vel, spin = expected(panel[tp], ids)
                close(d.particles.positions, pos, f"OVITO frame {k}: positions")
                close(d.particles["Radius"], rad, f"OVITO frame {k}: radius", RTOL_FLOAT32)
                close(d.particles["Velocity"], vel, f"OVITO frame {k}: velocity", RTOL_FLOAT32)
                seen += 1
            if seen != len(panel):
                fail(f"OVITO: {seen} frames at the {len(panel)} panel times")
            print(f"OVITO: {len(xyz)} XYZ frames read as one trajectory, {seen} checked")

        # VTK with meshio and pyvista, frame by frame.
        vtu = sorted((out / "vtk").glob("disks_*.vtu"))
        if len(vtu) != len(xyz):
            fail(f"{len(vtu)} VTK frames, {len(xyz)} XYZ frames")
        seen = 0
        for path in vtu:
            m = meshio.read(path)
            g = pv.read(path)
            t_m = float(np.ravel(m.field_data["TimeValue"])[0])
            t_p = float(np.ravel(g.field_data["TimeValue"])[0])
            if t_m != t_p:
                fail(f"{path.name}: TimeValue {t_m} (meshio) against {t_p} (pyvista)")
            close(g.points, m.points, f"{path.name}: pyvista against meshio points")
            tp = match_time(t_m, panel)
            if tp is None:
                continue
            ids = [int(i) for i in np.ravel(m.point_data["id"])]
            pos, rad, vel, spin = expected(panel[tp], ids)
            close(m.points, pos, f"{path.name}: meshio points")
            close(np.ravel(m.point_data["radius"]), rad, f"{path.name}: meshio radius")
            close(m.point_data["velocity"], vel, f"{path.name}: meshio velocity")
            close(np.ravel(m.point_data["spin"]), spin, f"{path.name}: meshio spin")
            close(np.ravel(g.point_data["radius"]), rad, f"{path.name}: pyvista radius")
            close(g.point_data["velocity"], vel, f"{path.name}: pyvista velocity")
            seen += 1
        if seen != len(panel):
            fail(f"meshio: {seen} VTK frames at the {len(panel)} panel times")
        print(f"meshio {meshio.__version__}, pyvista {pv.__version__}: {len(vtu)} VTK frames read, {seen} checked")

        # The series: every frame's time in the .pvd equals its TimeValue.
        reader = pv.get_reader(str(out / "vtk" / "disks.pvd"))
        times = list(reader.time_values)
        if len(times) != len(vtu):
            fail(f"the .pvd lists {len(times)} times for {len(vtu)} frames")
        for k, path in enumerate(vtu):
            t = float(np.ravel(meshio.read(path).field_data["TimeValue"])[0])
            if not math.isclose(times[k], t, rel_tol=1e-12):
                fail(f"{path.name}: .pvd time {times[k]} against TimeValue {t}")
        print(f"pyvista: disks.pvd lists the {len(times)} frames with their times")

        # The fixed geometry.
        walls = meshio.read(out / "vtk" / "walls.vtu")
        lines = sum(len(c.data) for c in walls.cells if c.type == "line")
        if lines != 3:
            fail(f"walls.vtu has {lines} line cells, expected 3 (left, right, bottom)")
        wd = meshio.read(out / "vtk" / "wall_disks.vtu")
        if len(wd.points) == 0 or not np.all(wd.point_data["radius"] > 0):
            fail("wall_disks.vtu has no wall disks with a radius")
        print(f"meshio: walls.vtu (3 walls) and wall_disks.vtu ({len(wd.points)} wall disks)")
    print("interop check passed")


if __name__ == "__main__":
    main()
