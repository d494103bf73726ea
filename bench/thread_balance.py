#!/usr/bin/python3
"""How well a myxo run uses its threads, counted in instructions (not timed).

Wall times on a shared VM swing by 2x (docs/NUMERICS.md "Two threads, counted"), so this
bench runs the command under callgrind with one output per thread and waiting threads asleep
(OMP_WAIT_POLICY=passive: a spinning thread would count instructions it does not work). Every
OpenMP region is an outlined function (`... [clone ._omp_fn.N]`); its inclusive count per
thread is that thread's share of the region. The critical path is the main thread's serial
instructions plus, for each region, its busiest thread's count; the estimate of the speed-up is
all threads' instructions over that path. It ignores memory bandwidth and the runtime's own
cost, so it bounds what the threads can give rather than predicting a wall time.

  bench/thread_balance.py [--threads 2] [--top 8] -- MYXO ARGS...
  e.g. bench/thread_balance.py -- build/cli/myxo run movie-2.6 --set output.duration=1 --out /tmp/tb
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

LINE = re.compile(r"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(.*\S)\s*$")


def inclusive(path):
    """(total, {function: inclusive count}) of one thread's callgrind file, one entry per
    function (the line naming its object; inlined pieces are attributed to other files)."""
    out = subprocess.run(["callgrind_annotate", "--auto=no", "--inclusive=yes", "--threshold=100", path],
                         check=True, capture_output=True, text=True).stdout
    total, funcs = 0, {}
    for line in out.splitlines():
        m = LINE.match(line)
        if not m:
            continue
        n, name = int(m.group(1).replace(",", "")), m.group(2)
        if name == "PROGRAM TOTALS":
            total = n
        elif name.endswith("]") and " [/" in name:
            key = name[: name.rindex(" [/")]
            key = key.split(":", 1)[1] if ":" in key else key
            funcs[key] = max(funcs.get(key, 0), n)
    return total, funcs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--top", type=int, default=8, help="regions to list")
    ap.add_argument("--keep", help="directory to keep the callgrind files in (default: a temporary one)")
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        sys.exit("thread_balance: give the myxo command after --")
    if a.keep:
        os.makedirs(a.keep, exist_ok=True)
        report(a, cmd, a.keep)
    else:
        with tempfile.TemporaryDirectory(prefix="myxo-tb-") as work:
            report(a, cmd, work)


def report(a, cmd, work):
    base = os.path.join(work, "cg.out")
    for f in glob.glob(base + "*"):
        os.remove(f)
    env = dict(os.environ, OMP_WAIT_POLICY="passive", OMP_NUM_THREADS=str(a.threads))
    if "--threads" not in cmd:
        cmd = cmd + ["--threads", str(a.threads)]
    log = os.path.join(work, "valgrind.log")
    run = subprocess.run(["valgrind", "--tool=callgrind", "--separate-threads=yes", "--log-file=" + log,
                          "--callgrind-out-file=" + base] + cmd, env=env, stdout=subprocess.DEVNULL)
    if run.returncode != 0:
        where = f"valgrind's log: {log}" if a.keep else "--keep DIR keeps valgrind's log"
        sys.exit(f"thread_balance: the command exited with {run.returncode} (its errors above; {where})")
    files = sorted(glob.glob(base + "-*"))
    if not files:
        sys.exit("thread_balance: callgrind wrote no per-thread files in " + work)
    threads = [inclusive(f) for f in files]
    regions = sorted({k for _, fs in threads for k in fs if "._omp_fn." in k})
    everything = sum(t for t, _ in threads)
    main_total, main_funcs = threads[0]
    serial = main_total - sum(main_funcs.get(r, 0) for r in regions)
    rows = []
    for r in regions:
        per = [fs.get(r, 0) for _, fs in threads]
        rows.append((max(per), per, r))
    path = serial + sum(m for m, _, _ in rows)
    rows.sort(reverse=True)
    print(f"command: {' '.join(cmd)}")
    print(f"threads with work: {len(threads)}; instructions per thread: " +
          ", ".join(f"{t / 1e9:.3f}e9" for t, _ in threads))
    print(f"serial (main thread outside regions): {serial / 1e9:.3f}e9 = {serial / everything:.1%} of all")
    print(f"{'region':<60} {'busiest':>9} {'share of busiest':>17}")
    for m, per, r in rows[: a.top]:
        name = re.sub(r"\(.*\)", "()", r)
        name = name[-60:]
        print(f"{name:<60} {m / 1e9:8.3f}e9 {m / max(1, sum(per)):16.1%}")
    print(f"critical path {path / 1e9:.3f}e9 of {everything / 1e9:.3f}e9: estimated speed-up "
          f"{everything / path:.2f}x on {a.threads} threads (ideal {a.threads:.2f}x)")


if __name__ == "__main__":
    main()
