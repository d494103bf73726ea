#!/usr/bin/python3
"""myxo against LAMMPS on the same bead chains (issue 12): prints two ratios measured in one run.

  1. force evaluation per core: ns per particle per right-hand-side evaluation (myxo, 1 thread)
     against ns per bead per step (LAMMPS, 1 rank);
  2. simulated time per wall time on 2 cores: myxo with 2 threads against LAMMPS with 2 MPI ranks.

The population is myxo's own: `myxo run movie-2.6` writes frame 0 (random start at the
scenario's density), this script turns it into a LAMMPS data file and deck:
  - atom_style full: one molecule per cell, charge q = +1 on the leading bead, -1 on the trailing
    bead (used only to compute the head - tail axis of each cell for the engine);
  - bond_style harmonic K = k^l / 2, r0 = l0; angle_style harmonic K = k^a / 2, theta0 = 180
    (LAMMPS's harmonic energies are K x^2, myxo's (1/2) k x^2);
  - contacts: the linear force k^c (W - r) between beads closer than W, tabulated (pair_style
    table), 1-2, 1-3 and 1-4 neighbours along a cell excluded (special_bonds lj 0 0 0);
  - engine: F^e / N per bead along the cell's head - tail axis (reduce/chunk over the molecule,
    chunk/spread/atom back to its beads, fix addforce), the axis refreshed every 50 steps
    (--axis-every; 0.24 s, in which a cell glides 0.016 um): evaluating the atom-style variables
    every step made them 81% of LAMMPS's time (173 ns per bead-step instead of 57), which an
    expert user would not accept;
  - drag: isotropic zeta^t per bead through fix nve + fix viscous zeta^t with mass zeta^t dt: the
    velocity-Verlet half kicks then give v = F / zeta^t and x += dt F / zeta^t, exactly overdamped
    forward Euler (after a first half step); dt = 4.8 ms, the largest step stable for these
    springs (issue 12).
LAMMPS has no anisotropic drag, no segment-segment contacts, no reversals and no adaptive step:
it is a cost peer, not a physics reference. The force-evaluation runs use dopri5, whose every
evaluation is a whole right-hand side (rosenbrock's Jacobian evaluates only the terms within
cells and is not counted as rhs evaluations), so wall_s / rhs_evaluations is the cost of one.
That figure includes the first simulated seconds, where dopri5's step grows past its stability
limit and some trial stages explode (segments of tens of um: the broad phase is then nearly all
pairs); "after the start" is the same run continued to twice as long, minus the first run:
the cost per evaluation from --force-seconds on.
The throughput runs use the scenario as shipped (Movie 2.6: rosenbrock at 2.5e-9 since
2026-12-20), or what --myxo-set changes; costs are from myxo's own summary.json.

Usage: bench/lammps_peer.py --myxo build/cli/myxo [--cells 500 5000] [--minutes 1]
Needs Debian's `lammps` (lmp, mpirun) and python3-h5py.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import h5py


def run(cmd, **kw):
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        sys.exit(f"lammps_peer: {' '.join(cmd)} failed ({p.returncode}):\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p.stdout, time.monotonic() - t0


def myxo_run(args, out, cells, minutes, threads, extra=(), frame_interval=None):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [args.myxo, "run", args.scenario, "--set", f"init.cells={cells}", "--set", f"output.duration={minutes}",
           "--set", f"output.frame_interval={frame_interval or minutes}", "--threads", str(threads), "--out", out]
    for s in list(args.myxo_set) + list(extra):
        cmd += ["--set", s]
    run(cmd)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def write_lammps_inputs(d, traj, summary):
    c = summary["parameters"]["cell"]
    N, W, l0 = c["N"], c["W"], c["l0"]
    side = summary["parameters"]["domain"]["side"]
    if not summary["parameters"]["domain"]["periodic"]:
        sys.exit("lammps_peer: the scenario must be periodic")
    with h5py.File(traj) as f:
        r = f["particles/cells/position/value"][0]
        k = f["observables/direction/value"][0]
    cells = len(k)
    atoms, bonds, angles = [], [], []
    for cell in range(cells):
        lead = 0 if k[cell] > 0 else N - 1
        for i in range(N):
            aid = cell * N + i + 1
            q = 1.0 if i == lead else (-1.0 if i == N - 1 - lead else 0.0)
            x = r[cell * N + i]
            atoms.append(f"{aid} {cell + 1} 1 {q:g} {x[0]:.17g} {x[1]:.17g} 0.0")
            if i + 1 < N:
                bonds.append(f"{len(bonds) + 1} 1 {aid} {aid + 1}")
            if i + 2 < N:
                angles.append(f"{len(angles) + 1} 1 {aid} {aid + 1} {aid + 2}")
    # myxo keeps cells whole, so a bead may lie outside [0, side): read_data remaps atoms of a
    # periodic box into it and sets their image flags, which keeps the chains whole.
    with open(os.path.join(d, "cells.data"), "w") as f:
        f.write("myxo population for LAMMPS (bench/lammps_peer.py)\n\n")
        f.write(f"{len(atoms)} atoms\n{len(bonds)} bonds\n{len(angles)} angles\n")
        f.write("1 atom types\n1 bond types\n1 angle types\n\n")
        f.write(f"0 {side:.17g} xlo xhi\n0 {side:.17g} ylo yhi\n")
        f.write("-1e-6 1e-6 zlo zhi\n\nMasses\n\n1 1e-15\n\nAtoms # full\n\n")
        f.write("\n".join(atoms) + "\n\nBonds\n\n" + "\n".join(bonds) + "\n\nAngles\n\n" + "\n".join(angles) + "\n")
    n = 2000
    rlo = 1e-3 * W
    with open(os.path.join(d, "contact.table"), "w") as f:
        f.write(f"CONTACT\nN {n} R {rlo:.17g} {W:.17g}\n\n")
        for i in range(n):
            x = rlo + (W - rlo) * i / (n - 1)
            f.write(f"{i + 1} {x:.17g} {0.5 * c['k_c'] * (W - x) ** 2:.17g} {c['k_c'] * (W - x):.17g}\n")
    return {"N": N, "W": W, "l0": l0, "k_l": c["k_l"], "k_a": c["k_a"], "F_bead": c["F_e"] / N,
            "zeta": c["zeta_t"], "particles": len(atoms)}


def deck(p, steps, dt, axis_every):
    # Atoms outside the box at read time: the data file holds unwrapped chains.
    return f"""units si
dimension 2
boundary p p p
atom_style full
atom_modify map array
read_data cells.data
special_bonds lj 0.0 0.0 0.0
bond_style harmonic
bond_coeff 1 {p['k_l'] / 2:.17g} {p['l0']:.17g}
angle_style harmonic
angle_coeff 1 {p['k_a'] / 2:.17g} 180.0
pair_style table linear 2000
pair_coeff 1 1 contact.table CONTACT {p['W']:.17g}
neighbor {0.3 * p['W']:.17g} bin
neigh_modify every 1 delay 0 check yes
compute pa all property/atom xu yu
variable hx atom q*c_pa[1]
variable hy atom q*c_pa[2]
compute cc all chunk/atom molecule
compute ht all reduce/chunk cc sum v_hx v_hy
compute hts all chunk/spread/atom cc c_ht[1] c_ht[2]
variable len atom sqrt(c_hts[1]^2+c_hts[2]^2)
variable fx atom {p['F_bead']:.17g}*c_hts[1]/v_len
variable fy atom {p['F_bead']:.17g}*c_hts[2]/v_len
fix eng all store/state {axis_every} v_fx v_fy
variable ex atom f_eng[1]
variable ey atom f_eng[2]
fix engine all addforce v_ex v_ey 0.0
mass 1 {p['zeta'] * dt:.17g}
fix move all nve
fix drag all viscous {p['zeta']:.17g}
fix flat all enforce2d
timestep {dt:.17g}
thermo {max(1, steps // 4)}
run {steps}
"""


def lammps(d, p, steps, dt, ranks, lmp, axis_every):
    with open(os.path.join(d, "in.cells"), "w") as f:
        f.write(deck(p, steps, dt, axis_every))
    cmd = [lmp, "-log", "none", "-echo", "none", "-in", "in.cells"]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    out, _ = run(cmd, cwd=d)
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", out)
    if not m:
        sys.exit(f"lammps_peer: no loop time in LAMMPS output:\n{out[-2000:]}")
    loop = float(m.group(1))
    return {"loop_s": loop, "ns_per_bead_step": loop / (steps * p["particles"]) * 1e9, "sim_per_wall": steps * dt / loop}


def median(xs):
    s = sorted(xs)
    return s[len(s) // 2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--myxo", required=True)
    ap.add_argument("--lmp", default="lmp")
    ap.add_argument("--scenario", default="movie-2.6")
    ap.add_argument("--cells", type=int, nargs="+", default=[500, 5000])
    ap.add_argument("--minutes", type=float, default=1.0, help="simulated minutes of the 2-core runs")
    ap.add_argument("--force-seconds", type=float, default=6.0, help="simulated seconds of the 1-core force runs")
    ap.add_argument("--dt", type=float, default=4.8e-3, help="LAMMPS's time step (s)")
    ap.add_argument("--axis-every", type=int, default=50,
                    help="LAMMPS steps between updates of the engine's axis (atom-style variables are slow)")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved rounds; medians are printed")
    ap.add_argument("--myxo-set", action="append", default=[], help="extra --set for myxo, e.g. solver.atol=1e-9")
    ap.add_argument("--keep", help="keep the work folder here")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="lammps_peer_")
    os.makedirs(work, exist_ok=True)
    print(f"lammps_peer: scenario {args.scenario}, work in {work}; medians of {args.repeat} interleaved rounds")
    print("cells  LAMMPS 1 rank  myxo 1 thread  force ratio | LAMMPS 2 ranks  myxo 2 threads  sim/wall ratio")
    print("       ns/bead-step   ns/particle-rhs (LAMMPS/myxo) | sim s/wall s    sim s/wall s    (myxo/LAMMPS)")
    for cells in args.cells:
        d = os.path.join(work, f"c{cells}")
        os.makedirs(d, exist_ok=True)
        s0 = myxo_run(args, os.path.join(d, "init"), cells, 0.001, 1)
        p = write_lammps_inputs(d, os.path.join(d, "init", "trajectory.h5"), s0)
        lf, mf, ms, l2, m2 = [], [], [], [], []
        for _ in range(args.repeat):
            steps = max(10, int(round(args.force_seconds / args.dt)))
            lf.append(lammps(d, p, steps, args.dt, 1, args.lmp, args.axis_every)["ns_per_bead_step"])
            dopri5 = ["solver.integrator=dopri5", "solver.atol=2.5e-10"]
            s = myxo_run(args, os.path.join(d, "force"), cells, args.force_seconds / 60, 1, dopri5)
            mf.append(s["timing"]["wall_s"] / (s["counts"]["rhs_evaluations"] * p["particles"]) * 1e9)
            # The same run on to twice as long (the same steps up to the first frame): the cost of
            # the evaluations after the start, whose trial stages can explode (NUMERICS).
            s2 = myxo_run(args, os.path.join(d, "force2"), cells, 2 * args.force_seconds / 60, 1, dopri5,
                          args.force_seconds / 60)
            ms.append((s2["timing"]["wall_s"] - s["timing"]["wall_s"]) * 1e9 /
                      ((s2["counts"]["rhs_evaluations"] - s["counts"]["rhs_evaluations"]) * p["particles"]))
            steps = max(10, int(round(args.minutes * 60 / args.dt)))
            l2.append(lammps(d, p, steps, args.dt, 2, args.lmp, args.axis_every)["sim_per_wall"])
            s = myxo_run(args, os.path.join(d, "rate"), cells, args.minutes, 2)
            m2.append(s["timing"]["simulated_s"] / s["timing"]["wall_s"])
        print(f"{cells:5d}  {median(lf):13.1f}  {median(mf):15.1f}  {median(lf) / median(mf):10.2f}x"
              f" | {median(l2):14.2f}  {median(m2):14.2f}  {median(m2) / median(l2):13.3f}x")
        print(f"       ranges: LAMMPS {min(lf):.1f}-{max(lf):.1f}, myxo {min(mf):.1f}-{max(mf):.1f} ns;"
              f" LAMMPS {min(l2):.2f}-{max(l2):.2f}, myxo {min(m2):.2f}-{max(m2):.2f} sim s/wall s")
        print(f"       after the start: myxo from {args.force_seconds:g} to {2 * args.force_seconds:g} simulated s"
              f" {median(ms):.1f} ns/particle-rhs ({min(ms):.1f}-{max(ms):.1f}), force ratio"
              f" {median(lf) / median(ms):.2f}x", flush=True)
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
