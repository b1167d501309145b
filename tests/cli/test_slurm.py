#!/usr/bin/python3
"""tools/slurm/mocap-clean.sbatch on a real, private, single-node Slurm (issue 19 point 2).

Starts its own munged (own key and socket) and slurmctld + slurmd (generated slurm.conf in a temp
dir, free loopback ports, state and spool in the temp dir), submits the job array of 3 tasks over
a small corpus (synthetic recordings, real files of ../shared/data, one bad file), waits for the
merge job's summary (polling squeue, capped generously), and checks: every output byte-identical
to a local `mocap-clean DIR -o OUT --jobs 1` run, the three shard summaries disjoint with the
union of all files, the merged summary equal to the local one (seconds aside), the bad file
listed as failed. Everything it started is stopped at the end, also on failure.
Needs root and Debian's slurm-wlm and munge; otherwise exits 77 (skip) saying why.
Usage: test_slurm.py MOCAP_CLEAN MOCAP_SYNTH SBATCH_SCRIPT
"""
import csv
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

clean, synth, script = [os.path.abspath(a) for a in sys.argv[1:4]]
here = os.path.dirname(os.path.abspath(__file__))
data = os.path.join(os.environ.get("MOCAP_SHARED") or os.path.join(here, "..", "..", "..", "shared"),
                    "data")
bad = os.path.join(here, "..", "formats", "bad", "bvh_bad_channel.bvh")

if os.geteuid() != 0:
    print("skip: needs root (slurmd and munged run as root here)")
    sys.exit(77)
need = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo"]
missing = [p for p in need if not shutil.which(p) and not os.path.exists("/usr/sbin/" + p)]
if missing:
    print("skip: missing %s (Debian packages slurm-wlm and munge; tools/deps.sh)" % " ".join(missing))
    sys.exit(77)


def which(p):
    return shutil.which(p) or "/usr/sbin/" + p


def free_ports(n):
    socks = []
    for _ in range(n):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        socks.append(s)
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def wait_for(cond, cap, what):
    """Poll cond() until true; give up after cap seconds (a generous bound, never asserted)."""
    end = time.monotonic() + cap
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.1)
    print("gave up waiting for " + what)
    return False


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def pid_of(path):
    try:
        with open(path) as f:
            return int(f.read().strip())
    except (OSError, ValueError):
        return None


def alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except OSError:
        return False


check = pyutil.Checks()
# meson's timeout sends SIGTERM: leave through the finally below, which stops the daemons
signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
tmp = tempfile.mkdtemp(prefix="mocap-slurm-")
os.chmod(tmp, 0o755)  # munged wants every directory above its socket searchable by all
run = os.path.join(tmp, "run")
os.mkdir(run)
os.chmod(run, 0o755)
env = dict(os.environ, SLURM_CONF=os.path.join(tmp, "slurm.conf"), MOCAP_CLEAN=clean)
started = {}
try:
    # munge: own key, socket, log, pid
    keydir = os.path.join(tmp, "munge")
    os.mkdir(keydir, 0o700)
    key = os.path.join(keydir, "munge.key")
    with open(key, "wb") as f:
        f.write(os.urandom(1024))
    os.chmod(key, 0o400)
    msock = os.path.join(run, "munge.sock")
    subprocess.run([which("munged"), "--socket=" + msock, "--key-file=" + key,
                    "--log-file=" + os.path.join(keydir, "log"),
                    "--pid-file=" + os.path.join(keydir, "pid"),
                    "--seed-file=" + os.path.join(keydir, "seed")], check=True)
    started["munged"] = os.path.join(keydir, "pid")

    host = socket.gethostname().split(".")[0]
    p1, p2 = free_ports(2)
    for d in ("state", "spool", "log", "out", "logs"):
        os.mkdir(os.path.join(tmp, d))
    with open(env["SLURM_CONF"], "w") as f:
        f.write("""ClusterName=mocaptest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={p1}
SlurmdPort={p2}
AuthType=auth/munge
AuthInfo=socket={msock}
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation={tmp}/state
SlurmdSpoolDir={tmp}/spool
SlurmctldPidFile={run}/slurmctld.pid
SlurmdPidFile={run}/slurmd.pid
SlurmctldLogFile={tmp}/log/slurmctld.log
SlurmdLogFile={tmp}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName={host} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP
""".format(host=host, p1=p1, p2=p2, msock=msock, tmp=tmp, run=run))
    subprocess.run([which("slurmctld"), "-f", env["SLURM_CONF"]], check=True, env=env)
    started["slurmctld"] = os.path.join(run, "slurmctld.pid")
    subprocess.run([which("slurmd"), "-f", env["SLURM_CONF"], "-N", host], check=True, env=env)
    started["slurmd"] = os.path.join(run, "slurmd.pid")

    def node_idle():
        r = subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True)
        return r.returncode == 0 and r.stdout.strip() == "idle"
    if not check(wait_for(node_idle, 60, "the node to be idle"), "private slurm: node idle"):
        raise SystemExit

    # the corpus: synthetic recordings in two folders, real files, one bad file
    corpus = os.path.join(tmp, "corpus")
    os.makedirs(os.path.join(corpus, "a", "b"))
    for i in range(5):
        sub = "a" if i < 3 else os.path.join("a", "b")
        subprocess.run([synth, "--duration", "2", "--seed", str(i + 1), "--gaps", "-o",
                        os.path.join(corpus, sub, "take%d.csv" % i)], check=True)
    # the real files are read in place (file arguments: outputs at their base names)
    realp = [os.path.join(data, rel) for rel in ("c3d/Eb015pi.c3d", "trc/T.trc", "htr/jab.HTR",
                                                 "bvh/test_mocapbank.bvh")
             if os.path.exists(os.path.join(data, rel))]
    shutil.copy(bad, os.path.join(corpus, "a", "broken.bvh"))

    local = os.path.join(tmp, "local")
    lr = subprocess.run([clean, corpus] + realp + ["-o", local, "--jobs", "1", "-q"],
                        capture_output=True, text=True)
    check(lr.returncode == 1, "local run: exit 1 (one bad file)", "rc %d" % lr.returncode)

    out = os.path.join(tmp, "out")
    sub = subprocess.run(["sbatch", "--parsable", "--array=0-2", "--chdir", tmp,
                          "--output", os.path.join(tmp, "logs", "task-%A_%a.out"),
                          script, out, corpus] + realp, env=env, capture_output=True, text=True)
    check(sub.returncode == 0, "sbatch --array=0-2 accepted", sub.stderr.strip())
    merged = os.path.join(out, "mocap-clean-summary.csv")

    def all_done():
        if not os.path.exists(merged):
            return False
        r = subprocess.run(["squeue", "-h"], env=env, capture_output=True, text=True)
        return r.returncode == 0 and r.stdout.strip() == ""
    ok = check(wait_for(all_done, 120, "the array and the merge job"),
               "array of 3 tasks and the merge job ran")
    if not ok:
        for f in sorted(os.listdir(os.path.join(tmp, "logs"))):
            print("--- " + f)
            print(open(os.path.join(tmp, "logs", f)).read())
        print(open(os.path.join(tmp, "log", "slurmctld.log")).read()[-3000:])
        raise SystemExit

    lrows = read_rows(os.path.join(local, "mocap-clean-summary.csv"))
    okrows = [r for r in lrows if r["status"] == "ok"]
    check(len(lrows) >= 6 and len(okrows) == len(lrows) - 1, "local run: all but the bad file ok",
          "%d rows, %d ok" % (len(lrows), len(okrows)))
    same = [r["output"] for r in okrows
            if open(os.path.join(local, r["output"]), "rb").read() ==
            open(os.path.join(out, r["output"]), "rb").read()]
    check(len(same) == len(okrows), "outputs byte-identical to the local run",
          "%d of %d" % (len(same), len(okrows)))
    shards = []
    for k in range(3):
        p = os.path.join(out, "mocap-clean-summary.shard-%d-of-3.csv" % k)
        shards.append([r["output"] for r in read_rows(p)] if os.path.exists(p) else None)
    check(all(s is not None for s in shards), "three shard summaries")
    if all(s is not None for s in shards):
        union = sorted(x for s in shards for x in s)
        check(union == sorted(r["output"] for r in lrows) and len(set(union)) == len(union),
              "shards disjoint, their union every file")
    mrows = read_rows(merged)
    key = ["input", "output", "frames", "markers", "gaps_filled", "status"]
    def strip(rows):
        return [tuple(r[k] for k in key) for r in rows]
    check(strip(mrows) == strip(lrows), "merged summary = local summary (seconds aside)")
    failed = [r["input"] for r in mrows if r["status"] == "failed"]
    check(failed == [os.path.join(corpus, "a", "broken.bvh")], "the bad file failed", str(failed))
    mlog = [f for f in os.listdir(out) if f.startswith("mocap-clean-merge-")]
    text = open(os.path.join(out, mlog[0])).read() if mlog else ""
    check("broken.bvh" in text and "1 failed" in text, "merge job lists the failure", text.strip()[-200:])
finally:
    # stop everything we started, also on failure
    if "slurmctld" in started:
        subprocess.run(["scontrol", "shutdown"], env=env, capture_output=True)
    for name in ("slurmd", "slurmctld", "munged"):
        pid = pid_of(started.get(name, ""))
        if pid and alive(pid):
            if name == "munged" or not wait_for(lambda: not alive(pid), 15, name + " to stop"):
                os.kill(pid, signal.SIGTERM)
                wait_for(lambda: not alive(pid), 15, name + " to stop after SIGTERM")
    shutil.rmtree(tmp, ignore_errors=True)
check.finish()
