#!/usr/bin/env python3
"""CTest `mdanalysis`: a trajectory written by `myxo run` opens in MDAnalysis's H5MD reader.

Usage: mdanalysis_test.py MYXO_BINARY SCRATCH_DIR

Runs a tiny demo (5 cells, 0.2 min, a frame every 0.05 min), opens trajectory.h5 with
MDAnalysis (Debian python3-mdanalysis) and checks atoms, frames, positions, box and times
against what h5py reads from the file and against the run's own parameters. Positions are in
metres with no `unit` attribute (MDAnalysis refuses "m"), hence convert_units=False; MDAnalysis
holds them as float32, so they are compared with the stored float64 values rounded to float32.
"""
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

if failures:
    sys.exit(f"mdanalysis_test: {len(failures)} check(s) failed")
print(f"mdanalysis_test: {path} opens in MDAnalysis {mda.__version__}: "
      f"{u.atoms.n_atoms} atoms, {traj.n_frames} frames")
