#!/usr/bin/python3
"""Malformed trajectories for test_reader (issue 15, item 6), built with h5py from a valid one.

usage: make.py VALID.h5 OUTDIR
Writes OUTDIR/<case>.h5 for every case below and prints one line per case:
"<case>.h5<TAB><text the reader's one-line error must contain>", or "=<n>" for a file that
must read as n complete frames. The valid file comes from
myxo::TrajectoryWriter (format 2, periodic 2D, velocity, cluster, segment_energy, checkpoint).
"""
import os
import shutil
import sys

import h5py
import numpy as np

valid, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
POS, DIR = "particles/cells/position", "observables/direction"
SERIES = [POS, DIR, "particles/cells/velocity", "observables/cluster", "observables/segment_energy",
          "particles/cells/box/edges"]
cases = []


def case(name, expect):
    def wrap(edit):
        path = os.path.join(out, name + ".h5")
        shutil.copyfile(valid, path)
        with h5py.File(path, "r+") as f:
            edit(f)
        cases.append((name + ".h5", expect))
        return edit
    return wrap


def set_scalar(f, name, value):
    f[name][()] = value


def replace(f, name, data, **kw):
    del f[name]
    f.create_dataset(name, data=data, **kw)


def resize_all(f, n):
    for s in (s for s in SERIES if s in f):
        for part in ("value", "step", "time"):
            f[s + "/" + part].resize(n, axis=0)


for name, v in [("width-negative", -1e-6), ("width-nan", np.nan), ("width-zero", 0.0), ("width-huge", 1.0)]:
    case(name, "parameters/width")(lambda f, v=v: set_scalar(f, "parameters/width", v))
case("box-nan", "parameters/box[0]")(lambda f: f["parameters/box"].__setitem__(0, np.nan))
case("box-huge", "parameters/box[1]")(lambda f: f["parameters/box"].__setitem__(1, 1e6))
case("box-zero-periodic", "parameters/box[0]")(lambda f: f["parameters/box"].__setitem__(0, 0.0))
case("cells-zero", "parameters/cells")(lambda f: set_scalar(f, "parameters/cells", 0))
case("cells-huge", "parameters/cells")(lambda f: set_scalar(f, "parameters/cells", 2**31 - 1))
case("cells-more-than-stored", POS + "/value has shape")(lambda f: set_scalar(f, "parameters/cells", 4))
case("N-fewer-than-stored", POS + "/value has shape")(lambda f: set_scalar(f, "parameters/N", 3))
case("N-negative", "parameters/N")(lambda f: set_scalar(f, "parameters/N", -4))
case("dimension-7", "parameters/dimension")(lambda f: set_scalar(f, "parameters/dimension", 7))
case("format-9", "myxo_format 9")(lambda f: f["parameters"].attrs.__setitem__("myxo_format", np.int32(9)))
case("frames-1e8", "frames but the file stores only")(lambda f: resize_all(f, 10**8))
case("frames-2e40", "frames but the file stores only")(lambda f: resize_all(f, 2**40))
# One dataset resized alone is not malformed: the complete frames are the minimum over all
# datasets (docs/FORMAT.md), so these read as the 5 frames written, with nothing allocated.
case("position-frames-1e8", "=5")(lambda f: f[POS + "/value"].resize(10**8, axis=0))
case("time-frames-2e40", "=5")(lambda f: f[POS + "/time"].resize(2**40, axis=0))


def poke(name, index, value):
    def edit(f):
        d = f[name]
        a = d[index[0]]
        a[index[1:]] = value
        d[index[0]] = a
    return edit


case("position-nan", POS + "/value: frame 2 holds nan")(poke(POS + "/value", (2, 5, 1), np.nan))
case("position-inf", POS + "/value: frame 0 holds inf")(poke(POS + "/value", (0, 0, 0), np.inf))
case("position-minus-inf", POS + "/value: frame 1 holds -inf")(poke(POS + "/value", (1, 3, 0), -np.inf))
case("velocity-nan", "particles/cells/velocity/value: frame 4 holds nan")(
    poke("particles/cells/velocity/value", (4, 0, 1), np.nan))
case("direction-zero", DIR + "/value: frame 3 holds 0")(poke(DIR + "/value", (3, 1), 0))
case("direction-99", DIR + "/value: frame 0 holds 99")(poke(DIR + "/value", (0, 2), 99))
case("cluster-minus-7", "observables/cluster/value: frame 1 holds -7")(poke("observables/cluster/value", (1, 0), -7))
case("segment-energy-nan", "observables/segment_energy/value: frame 2 holds nan")(
    poke("observables/segment_energy/value", (2, 4), np.nan))
case("time-nan", POS + "/time: frame 3 has time nan")(lambda f: f[POS + "/time"].__setitem__(3, np.nan))
case("time-inf", POS + "/time: frame 0 has time inf")(lambda f: f[POS + "/time"].__setitem__(0, np.inf))
case("time-decreasing", POS + "/time: frame 2 has time")(lambda f: f[POS + "/time"].__setitem__(2, 1.0))
case("step-negative", POS + "/step: frame 1 has step -5")(lambda f: f[POS + "/step"].__setitem__(1, -5))
case("position-2-columns", POS + "/value has shape")(
    lambda f: replace(f, POS + "/value", f[POS + "/value"][:, :, :2], maxshape=(None, None, 2), chunks=True))
case("position-strings", POS + "/value is not numeric")(
    lambda f: replace(f, POS + "/value", np.full(f[POS + "/value"].shape, b"x", dtype="S8")))
case("time-2d", POS + "/time must be 1-dimensional")(
    lambda f: replace(f, POS + "/time", np.zeros((f[POS + "/time"].shape[0], 2))))
case("direction-missing", "missing group /" + DIR)(lambda f: f.__delitem__("observables/direction"))
case("time-missing", "missing dataset " + POS + "/time")(lambda f: f.__delitem__(POS + "/time"))
case("box-dimension-2", "box dimension 2")(
    lambda f: f["particles/cells/box"].attrs.__setitem__("dimension", np.int32(2)))
case("boundary-weird", "box boundary")(
    lambda f: f["particles/cells/box"].attrs.__setitem__("boundary", np.array([b"periodic", b"x", b"none"])))
case("h5md-version-2", "H5MD version 2")(lambda f: f["h5md"].attrs.__setitem__("version", np.array([2, 0], "i4")))

# Not HDF5 at all: text, nothing, and half a file (HDF5 checks the end-of-file address).
for name, data in [("text", b"cell,particle,x_um,y_um,direction\n"), ("empty", b"")]:
    with open(os.path.join(out, name + ".h5"), "wb") as f:
        f.write(data)
    cases.append((name + ".h5", "not an HDF5 file" if data else "not an HDF5 file"))
with open(valid, "rb") as f:
    whole = f.read()
with open(os.path.join(out, "half.h5"), "wb") as f:
    f.write(whole[: len(whole) // 2])
cases.append(("half.h5", "half.h5: "))  # truncated: no frame survives, or its metadata is gone

for name, expect in cases:
    print(name + "\t" + expect)
