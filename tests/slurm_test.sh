#!/usr/bin/env bash
# CTest `slurm` (issue 17): a real single-node Slurm, started here and stopped here whatever
# happens. munged with a generated key, slurmctld and slurmd on localhost from a generated
# slurm.conf (one node of `nproc` CPUs and 90 % of the memory), all in a scratch folder; then a
# 6-run sweep through `myxo sweep --slurm --submit`, waited for with squeue, collected with
# `--collect`, and compared with the local runner: the same table (all columns but the wall
# time) and bit-identical trajectories (every dataset under /particles and /observables); then
# two short movies through `myxo produce --slurm --submit`, compared with a local produce.
# The cluster is private to the test: never /etc/munge, /etc/slurm or the default ports (its own
# key, munge socket, state folder, and ports 20000 + PID mod 20000), so another Slurm on the
# machine is left alone; the leak check looks for processes naming the test's folders, since a
# bare `pgrep slurmctld` would also see other users' daemons.
# Usage: slurm_test.sh MYXO_BINARY SCRATCH_DIR [PYTHON3]
# Exit 77 (skipped) when Debian's slurm-wlm and munge are not installed or we are not root,
# unless CI=true: then that is a failure (CI must start every service its tests need).
set -u
myxo=$1
dir=$2
py=${3:-/usr/bin/python3}
export PATH=/usr/sbin:/sbin:$PATH
rm -rf "$dir" && mkdir -p "$dir"

unavailable() {
  if [ "${CI:-}" = true ]; then echo "FAIL: $1 (CI=true: a missing service is a failure)"; exit 1; fi
  echo "SKIP: $1"; exit 77
}
for p in munged munge slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$p" >/dev/null 2>&1 || unavailable "$p not found (Debian: slurm-wlm munge; scripts/install-deps.sh)"
done
[ "$(id -u)" -eq 0 ] || unavailable "not root: slurmd and the test's munged run as root"

# Short paths: munge's and slurmstepd's Unix sockets live here (108-byte limit).
S=$(mktemp -d /tmp/myxo-slurm.XXXXXX)
chmod 711 "$S"
started=()
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
wait_job() {  # JOB SECONDS: until the job has left the queue; exits the test after SECONDS
  local deadline=$((SECONDS + $2))
  while [ -n "$(squeue -h -j "$1" 2>/dev/null)" ]; do
    [ $SECONDS -lt $deadline ] || { fail "job $1 not done after $2 s:"; squeue -j "$1" -o "%i %T %r"; exit 1; }
    sleep 1
  done
  echo "ok: job $1 left the queue"
}
stop_daemons() {  # by the PIDs in their pid files, then a check that nothing of ours is left
  local rc=$? f pid i
  if [ -s "$S/slurmctld.pid" ]; then  # no task may outlive the test (slurmstepd survives slurmd)
    scancel --quiet --full --signal=KILL --partition=test 2>/dev/null
    for i in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for f in "$S/slurmd.pid" "$S/slurmctld.pid" "$S/munge/munged.pid"; do
    [ -s "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null
    for i in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && { echo "note: $f: $pid ignored SIGTERM; SIGKILL"; kill -9 "$pid" 2>/dev/null; }
  done
  sleep 0.2
  if pgrep -f -- "$S/" >/dev/null || pgrep -f -- "$dir/" >/dev/null; then
    echo "FAIL: daemons or tasks left running:"; pgrep -a -f -- "$S/"; pgrep -a -f -- "$dir/"; rc=1
  else
    echo "ok: no daemon or task left running (pgrep -f $S/ and pgrep -f $dir/ are empty)"
  fi
  if [ "$rc" -ne 0 ] && [ -d "$S/log" ]; then
    for f in "$S"/log/*.log; do echo "--- $f (last lines)"; tail -n 15 "$f"; done
  fi
  rm -rf "$S"
  exit "$rc"
}
trap stop_daemons EXIT
trap 'exit 1' INT TERM

# munge: a generated key in the scratch folder, its own socket (slurm.conf AuthInfo points to it).
mkdir -p "$S/munge" "$S/state" "$S/spool" "$S/log"
chmod 700 "$S/munge"
dd if=/dev/urandom of="$S/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$S/munge/munge.key"
sock=$S/munge/munge.socket
munged --force --socket="$sock" --key-file="$S/munge/munge.key" --log-file="$S/log/munged.log" \
  --pid-file="$S/munge/munged.pid" --seed-file="$S/munge/munged.seed" || { fail "munged did not start"; exit 1; }
munge -S "$sock" -n | unmunge -S "$sock" >/dev/null || { fail "munge credential round trip"; exit 1; }
echo "ok: munged (key and socket in $S/munge)"

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(free -m | awk '/^Mem:/ {print $2}') * 9 / 10 ))
port=$(( 20000 + $$ % 20000 ))  # two ports of our own: another test's Slurm can run meanwhile
export SLURM_CONF=$S/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=myxotest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/builtin
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
MinJobAge=300
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF" || { fail "slurmctld did not start"; exit 1; }
slurmd -f "$SLURM_CONF" || { fail "slurmd did not start"; exit 1; }
state=""
for i in $(seq 100); do
  state=$(sinfo -h -o %T 2>/dev/null | head -n 1)
  [ "$state" = idle ] && break
  sleep 0.3
done
[ "$state" = idle ] || { fail "node not idle after 30 s (sinfo: '$state')"; exit 1; }
echo "ok: slurmctld and slurmd up, node $host idle ($cpus CPUs, $mem MB)"

# The sweep: 2 stiffnesses x 3 seeds, 20 cells for 0.5 min (about a second each).
cat > "$dir/sweep.toml" <<'EOF'
# slurm_test.sh: 6 small runs
scenario = "demo"
seeds = [1, 2, 3]
set = ["output.duration=0.5", "output.frame_interval=0.1", "init.cells=20"]
[axes]
"cell.bending" = [1.2e-23, 6.1e-22]
EOF
out=$("$myxo" sweep "$dir/sweep.toml" --out "$dir/array" --slurm --submit --partition test 2>&1)
echo "$out"
job=$(sed -n 's/^submitted job \([0-9][0-9]*\) (6 tasks).*/\1/p' <<<"$out")
[ -n "$job" ] || { fail "myxo sweep --slurm --submit printed no job id of 6 tasks"; exit 1; }
echo "ok: submitted job $job"
scontrol show job "$job" > "$dir/job.txt" 2>&1
grep -q "TimeLimit=00:10:00" "$dir/job.txt" && grep -q "MinMemoryNode=320M" "$dir/job.txt" &&
  grep -q "CPUs/Task=1" "$dir/job.txt" || fail "the job's requests are not the script's (scontrol: $(head -c 600 "$dir/job.txt"))"
wait_job "$job" 90
for i in 0 1 2 3 4 5; do
  grep -q "^task $i: .*: complete" "$dir/array/slurm/task-$i.log" 2>/dev/null ||
    fail "task $i: no 'complete' in its log: $(tail -n 3 "$dir/array/slurm/task-$i.log" 2>&1)"
done

"$myxo" sweep "$dir/sweep.toml" --out "$dir/array" --collect || fail "--collect exit $? after the job"
"$myxo" sweep "$dir/sweep.toml" --out "$dir/local" >/dev/null || fail "local sweep"
"$myxo" sweep "$dir/sweep.toml" --out "$dir/local" >/dev/null || fail "local sweep, second call (re-reads)"
"$py" - "$dir/array" "$dir/local" <<'EOF' || fail "tables or trajectories differ"
import csv, hashlib, os, sys
import h5py
a, b = sys.argv[1], sys.argv[2]
def table(d):
    rows = list(csv.reader(open(os.path.join(d, "table.csv"))))
    w = rows[0].index("wall[s]")
    return [r[:w] + r[w + 1:] for r in rows]
ta, tb = table(a), table(b)
assert len(ta) == 7, "want 6 rows, got %d" % (len(ta) - 1)
assert ta == tb, "tables differ:\n%s\n%s" % (ta, tb)
assert all(r[-1] == "complete" for r in ta[1:]), ta
def digest(path):
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) and n.split("/")[0] in ("particles", "observables") else None)
        assert any(n.endswith("position/value") for n in names), names
        for n in sorted(names):
            h.update(n.encode()); h.update(f[n][()].tobytes())
    return h.hexdigest()
runs = [r[0] for r in ta[1:]]
da = [digest(os.path.join(a, r, "trajectory.h5")) for r in runs]
db = [digest(os.path.join(b, r, "trajectory.h5")) for r in runs]
assert da == db, "trajectories differ: %s" % [r for r, x, y in zip(runs, da, db) if x != y]
assert len(set(da)) == 6, "runs with equal trajectories: the hash sees no physics"
print("ok: table equal to the local runner's (but wall[s]); 6 trajectories bit-identical, 6 distinct")
EOF
# myxo produce --slurm: two short movies, one array task each; the same table and trajectories
# as a local produce.
prod=(produce 'movie-2.[12]' --duration 0.2)
out=$("$myxo" "${prod[@]}" --out "$dir/produce-array" --slurm --submit 2>&1)
echo "$out"
pjob=$(sed -n 's/^submitted job \([0-9][0-9]*\) (2 tasks).*/\1/p' <<<"$out")
[ -n "$pjob" ] || { fail "myxo produce --slurm --submit printed no job id of 2 tasks"; exit 1; }
"$myxo" "${prod[@]}" --out "$dir/produce-local" --calibrate 0 >/dev/null 2>&1 || fail "local produce"
wait_job "$pjob" 60
"$py" - "$dir/produce-array" "$dir/produce-local" <<'EOF' || fail "produce: tables or trajectories differ"
import csv, hashlib, os, sys
import h5py
a, b = sys.argv[1], sys.argv[2]
def rows(d):
    return {r["movie"]: r for r in csv.DictReader(open(os.path.join(d, "produce.csv")))}
ra, rb = rows(a), rows(b)
assert sorted(ra) == ["movie-2.1", "movie-2.2"] == sorted(rb), (sorted(ra), sorted(rb))
def digest(d, m):
    h = hashlib.sha256()
    with h5py.File(os.path.join(d, m, "trajectory.h5"), "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) and n.startswith("particles") else None)
        for n in sorted(names):
            h.update(n.encode()); h.update(f[n][()].tobytes())
    return h.hexdigest()
for m in ra:
    assert ra[m]["status"] == "complete", (m, ra[m]["status"])
    for k in ("simulated [min]", "accepted steps", "rejected steps", "cells", "trajectory [bytes]"):
        assert ra[m][k] == rb[m][k], (m, k, ra[m][k], rb[m][k])
    assert int(ra[m]["movie [bytes]"]) > 0 and int(ra[m]["poster [bytes]"]) > 0, ra[m]
    assert digest(a, m) == digest(b, m), "%s: trajectories differ" % m
assert digest(a, "movie-2.1") != digest(a, "movie-2.2"), "the two movies' trajectories are equal: the hash sees nothing"
print("ok: produce through Slurm: 2 movies complete, the local produce's steps and trajectories")
EOF
[ "$fails" -eq 0 ] || { echo "$fails check(s) failed"; exit 1; }
echo "slurm test passed"
