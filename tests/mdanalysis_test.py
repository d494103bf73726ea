#!/usr/bin/env python3
"""CTest `mdanalysis`: a trajectory written by `myxo run` opens in MDAnalysis's H5MD reader.

Usage: mdanalysis_test.py MYXO_BINARY SCRATCH_DIR

Runs a tiny demo (5 cells, 0.2 min, a frame every 0.05 min), opens trajectory.h5 with
MDAnalysis (Debian python3-mdanalysis) and checks atoms, frames, positions, box and times
against what h5py reads from the file and against the run's own parameters. Positions are in
metres with no `unit` attribute (MDAnalysis refuses "m"), hence convert_units=False; MDAnalysis
holds them as float32, so they are compared with the stored float64 values rounded to float32.
Then a 3D run (movie-6.1's model, 5 cells): its z column in MDAnalysis, the layout VMD's H5MD
plugin reads, and `myxo analyze` on it.
"""
import json
import os
import shutil
import subprocess
import sys
import warnings

warnings.simplefilter("ignore", DeprecationWarning)  # MDAnalysis 2.4 imports xdrlib
try:
    import h5py
    import numpy as np
    import MDAnalysis as mda
except ImportError as e:
    sys.exit(f"mdanalysis_test: {e} (install python3-mdanalysis python3-h5py: scripts/install-deps.sh)")

myxo, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
out = os.path.join(scratch, "run")
cells, duration_min, interval_min = 5, 0.2, 0.05
subprocess.run([myxo, "run", "demo", "--threads", "1", "--set", f"init.cells={cells}",
                "--set", f"output.duration={duration_min}", "--set", f"output.frame_interval={interval_min}",
                "--out", out], check=True)
path = os.path.join(out, "trajectory.h5")

failures = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


with h5py.File(path, "r") as f:
    N = int(f["parameters/N"][()])
    check(int(f["parameters/cells"][()]) == cells, f"parameters/cells == {cells}")
    check(int(f["parameters/dimension"][()]) == 2, "parameters/dimension == 2 (a 2D run)")
    check(int(f["parameters"].attrs["myxo_format"]) == 2, "parameters@myxo_format == 2")
    pos = f["particles/cells/position/value"][:]       # frames x cells*N x 3, m
    times = f["particles/cells/position/time"][:]      # s
    steps = f["particles/cells/position/step"][:]
    direction = f["observables/direction/value"][:]
    box = f["parameters/box"][:]
    width = float(f["parameters/width"][()])

expected_frames = round(duration_min / interval_min) + 1  # t = 0, 3, 6, 9, 12 s
check(pos.shape == (expected_frames, cells * N, 3), f"h5py: position/value has shape {pos.shape}")
check(np.all(pos[:, :, 2] == 0), "h5py: z column is 0 in every frame")
check(np.allclose(times, np.arange(expected_frames) * interval_min * 60, rtol=0, atol=1e-9),
      f"h5py: frame times {times.tolist()} s")

u = mda.Universe.empty(cells * N, trajectory=True)
u.load_new(path, format="H5MD", convert_units=False)
traj = u.trajectory
check(u.atoms.n_atoms == cells * N, f"MDAnalysis: {u.atoms.n_atoms} atoms (cells*N = {cells * N})")
check(traj.n_frames == expected_frames, f"MDAnalysis: {traj.n_frames} frames")
side = float(box[0])
check(side > 0 and box[1] == side, f"periodic demo box {side:.6e} m")
want_box = np.array([box[0], box[1], width, 90, 90, 90], dtype=np.float32)
for i, ts in enumerate(traj):
    same_pos = np.array_equal(ts.positions, pos[i].astype(np.float32))
    check(same_pos, f"frame {i}: positions equal the stored ones (float32), z = 0")
    check(np.array_equal(ts.dimensions, want_box), f"frame {i}: box {ts.dimensions.tolist()} (x, y: domain, z: W)")
    check(ts.time == times[i], f"frame {i}: time {ts.time} s")
    check(ts.data["step"] == steps[i], f"frame {i}: step {ts.data['step']}")
    check(np.array_equal(ts.data["direction"], direction[i]), f"frame {i}: observables/direction")

# A 3D run (Movie 6.1's model, 5 cells): MDAnalysis reads the z column as stored, and the file
# meets what VMD's H5MD plugin (github.com/h5md/VMD-h5mdplugin, libh5md.c; VMD itself is not a
# Debian package) expects: it takes every group named "position" anywhere in the file, reads its
# value as [frames][atoms][3] floats into a buffer of 3 per atom, all such groups with one frame
# count, and reads box/edges/value whole as frames x 3 x 3 (so it must have exactly that shape).
# The z boundary is "none": z never wraps (docs/MODEL.md D59).
out3 = os.path.join(scratch, "run3d")
subprocess.run([myxo, "run", "movie-6.1", "--threads", "1", "--set", f"init.cells={cells}",
                "--set", f"output.duration={duration_min}", "--set", f"output.frame_interval={interval_min}",
                "--out", out3], check=True)
path3 = os.path.join(out3, "trajectory.h5")
positions = []
with h5py.File(path3, "r") as f:
    check(int(f["parameters/dimension"][()]) == 3, "3D: parameters/dimension == 3")
    N3 = int(f["parameters/N"][()])
    pos3 = f["particles/cells/position/value"][:]
    width3 = float(f["parameters/width"][()])
    boundary = [b.decode() if isinstance(b, bytes) else b for b in f["particles/cells/box"].attrs["boundary"]]
    edges = f["particles/cells/box/edges/value"][:]
    f.visititems(lambda name, o: positions.append(name) if name.split("/")[-1] == "position"
                 and isinstance(o, h5py.Group) else None)
check(boundary == ["periodic", "periodic", "none"], f"3D: box boundary {boundary}")
check(positions == ["particles/cells/position"], f"3D: groups named position {positions} (VMD reads each)")
check(pos3.shape == (expected_frames, cells * N3, 3), f"3D: position/value shape {pos3.shape}")
check(edges.shape == (pos3.shape[0], 3, 3), f"3D: box/edges/value shape {edges.shape} (VMD: frames x 3 x 3)")
z = pos3[:, :, 2]
check(np.all(z > 0.5 * width3 - 0.02e-6) and np.all(z < 0.5 * width3 + 0.06e-6),
      f"3D: z within [W/2 - 0.02, W/2 + 0.06] um on the substratum ({z.min():.4e} .. {z.max():.4e} m)")
check(not np.all(z == z[0, 0]), "3D: z is not one constant (a real third column)")
u3 = mda.Universe.empty(cells * N3, trajectory=True)
u3.load_new(path3, format="H5MD", convert_units=False)
check(u3.trajectory.n_frames == expected_frames, f"3D MDAnalysis: {u3.trajectory.n_frames} frames")
for i, ts in enumerate(u3.trajectory):
    check(np.array_equal(ts.positions, pos3[i].astype(np.float32)), f"3D frame {i}: positions (x, y, z) as stored")
# myxo analyze on the 3D run: measures on the substrate plane (x, y), docs/MODEL.md D27.
subprocess.run([myxo, "analyze", path3, "--out", os.path.join(out3, "analysis"), "--no-plots"], check=True)
with open(os.path.join(out3, "analysis", "analysis.json")) as fh:
    a = json.load(fh)
# The same measure from the stored x, y alone (thesis 2.2, pole to pole: the sum of the cell's
# segment vectors, each by minimum image), so a z component cannot enter it.
side3 = float(edges[0, 0, 0])
C = []
for fr in pos3:
    seg = np.diff(fr[:, :2].reshape(cells, N3, 2), axis=1)
    seg -= side3 * np.round(seg / side3)
    axis = seg.sum(axis=1)
    e2 = np.exp(2j * np.arctan2(axis[:, 1], axis[:, 0]))
    C.append((abs(e2.sum()) ** 2 - cells) / (cells * (cells - 1)))
check(abs(a["mean_alignment"] - np.mean(C)) < 1e-9,
      f"3D analyze: mean_alignment {a['mean_alignment']:.6f} = C of the (x, y) projection {np.mean(C):.6f}")

if failures:
    sys.exit(f"mdanalysis_test: {len(failures)} check(s) failed")
print(f"mdanalysis_test: {path} and the 3D {path3} open in MDAnalysis {mda.__version__}: "
      f"{u.atoms.n_atoms} atoms, {traj.n_frames} frames")
