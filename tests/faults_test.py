#!/usr/bin/env python3
"""Fault tests of every kind of output grasp writes (issue 13, part 3; docs/reliability.md, "Faults").

Usage: faults_test.py PATH/TO/grasp SOURCE_DIR MODE[+MODE...] (several share their inputs), MODE one of
  kill        SIGKILL at random moments while each output kind is written: the file is the old one or the whole new one
  disk        a full disk (a tmpfs filled to the brim, where mounting is allowed) and an injected write failure
              (RLIMIT_FSIZE with SIGXFSZ ignored: write() fails with EFBIG; needs no privileges): exit 1 naming the
              path, the old output untouched, no partial or temporary file
  readonly    a read-only output folder (a tmpfs remounted read-only, and a folder the unprivileged user "nobody" may
              not write, through setpriv), a missing folder (created) and one that cannot be created: exit 1 naming it
  concurrent  two runs writing one folder at once (the same file names and different ones): every file is a whole
              output of one of them, none torn or mixed, no temporary left
Everything is written under one mktemp folder, removed at the end. Mounts are made inside a private mount namespace
(unshare), so they vanish with this process even when it is killed. GRASP_FAULTS_KILLS: random kills per output kind
(default 4, half timed, half at a write; the hook's kill comes on top); GRASP_FAULTS_SEED: the random seed.
"""
import hashlib
import json
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zipfile

GRASP, SRC, MODE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), sys.argv[3]
DATA = os.path.join(SRC, "data")
SCENES = os.path.join(DATA, "scenes")
CALIBRATION = os.path.join(DATA, "calibration", "dobot_eye_to_hand.json")
# AtomicFileWriter's named temporary: ".NAME.tmpPID_RANDOM" beside the target (core/io_util.h).
TMP_RE = re.compile(r"^\..+\.tmp\d+_\d+$")
TINY = {"net": {"width": 0.125, "rem": True, "rem_channels": 64}, "augment": {"input_px": 96},
        "train": {"epochs": 10, "batch": 4, "views_per_sample": 1, "warmup_epochs": 0}}
ENV = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "2"),
           OMP_WAIT_POLICY=os.environ.get("OMP_WAIT_POLICY", "PASSIVE"))
ENV.pop("GRASP_TEST_KILL_WRITING", None)

passed, failed = 0, 0


def ok(msg):
    global passed
    passed += 1
    print("ok: " + msg, flush=True)


def bad(msg):
    global failed
    failed += 1
    print("FAIL: " + msg, flush=True)


def check(cond, msg, detail=""):
    if cond:
        ok(msg)
    else:
        bad(msg + (": " + detail if detail else ""))
    return cond


def run(args, env=None, preexec=None, user=None, timeout=300):
    cmd = [GRASP] + args
    if user:
        cmd = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"] + cmd
    return subprocess.run(cmd, env=env or ENV, preexec_fn=preexec, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=timeout)


def must(args, **kw):
    r = run(args, **kw)
    if r.returncode != 0:
        raise RuntimeError("grasp %s: exit %d\n%s" % (" ".join(args), r.returncode, r.stderr[-2000:]))
    return r


# ---- the state of an output folder ------------------------------------------------------------------------------

def read_tree(root):
    """{relative path: bytes} of every regular file below root (temporaries included)."""
    out = {}
    if os.path.isfile(root):
        with open(root, "rb") as f:
            return {"": f.read()}
    for d, _, files in os.walk(root):
        for n in files:
            p = os.path.join(d, n)
            with open(p, "rb") as f:
                out[os.path.relpath(p, root)] = f.read()
    return out


def temporaries(tree):
    return sorted(r for r in tree if TMP_RE.match(os.path.basename(r)))


def restore(root, state):
    """Makes root hold exactly `state` (rewriting only what differs)."""
    now = read_tree(root) if os.path.exists(root) else {}
    for r in now:
        if r not in state:
            os.remove(os.path.join(root, r))
    for r, b in state.items():
        if now.get(r) != b:
            p = os.path.join(root, r)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, "wb") as f:
                f.write(b)
    os.makedirs(root, exist_ok=True)


def complete(rel, b):
    """Whether a file's bytes are a whole output of its kind (for outputs that differ from run to run)."""
    try:
        if rel.endswith(".json"):
            json.loads(b)
            return b.endswith(b"\n")
        if rel.endswith(".pt"):
            import io
            with zipfile.ZipFile(io.BytesIO(b)) as z:
                return z.testzip() is None and any(n.endswith("data.pkl") for n in z.namelist())
        if rel.endswith(".png"):
            return b.startswith(b"\x89PNG\r\n\x1a\n") and b.endswith(b"IEND\xaeB`\x82")
        if rel.endswith(".csv"):
            lines = b.decode().split("\n")
            return lines[-1] == "" and len({len(l.split(",")) for l in lines[:-1]}) == 1
        return len(b) > 0 and b.endswith(b"\n")
    except Exception:
        return False


def writing_in(pid, root, raw=False):
    """Output files the process has open below root: AtomicFileWriter's temporaries, unnamed (O_TMPFILE,
    "DIR/#INODE (deleted)") or named. raw: the link texts, one per temporary (to count distinct writes)."""
    found = []
    try:
        fds = os.listdir("/proc/%d/fd" % pid)
    except OSError:
        return found
    for fd in fds:
        try:
            t = os.readlink("/proc/%d/fd/%s" % (pid, fd))
        except OSError:
            continue
        if t.startswith(root + "/") and ("/#" in t or "(deleted)" in t or TMP_RE.match(os.path.basename(t))):
            found.append(t if raw else os.path.relpath(t.replace(" (deleted)", ""), root))
    return found


def stop(p):
    """SIGSTOP, then wait until the process is stopped (so /proc shows the moment the kill lands)."""
    os.kill(p.pid, signal.SIGSTOP)
    for _ in range(200):
        try:
            with open("/proc/%d/stat" % p.pid) as f:
                if f.read().rsplit(")", 1)[1].split()[0] in ("T", "t", "Z"):
                    return
        except OSError:
            return
        time.sleep(0.001)


# ---- the output kinds -------------------------------------------------------------------------------------------

class Kind:
    """One kind of output: the commands writing its old and its new version into folder OUT (each a function of
    OUT), the file the kill hook aims at, the files an injected failure must name, and whether its new version is
    the same bytes every time (else it is checked for completeness)."""

    def __init__(self, name, old, new, target, deterministic=True, rlimit=1000, torch=False):
        self.name, self.old, self.new, self.target = name, old, new, target
        self.deterministic, self.rlimit, self.torch = deterministic, rlimit, torch


def has_network():
    r = run(["train"])
    return "GRASP_WITH_TORCH=OFF" not in r.stdout + r.stderr


class Inputs:
    """Small inputs shared by the kinds, made when first asked for: predictions and refined grasps of the shipped
    scenes, a synthetic recording, a tiny training config."""

    def __init__(self, T):
        self.dir = os.path.join(T, "inputs")
        os.makedirs(self.dir)
        with open(self.dir + "/tiny.json", "w") as f:
            json.dump(TINY, f)
        self.tiny = self.dir + "/tiny.json"

    def pred(self):
        p = self.dir + "/pred.json"
        if not os.path.exists(p):
            must(["detect", "--dataset", SCENES, "--out", p])
        return p

    def refined(self):
        p = self.dir + "/refined.json"
        if not os.path.exists(p):
            must(["refine", "--dataset", SCENES, "--in", self.pred(), "--out", p])
        return p

    def rec(self):
        p = self.dir + "/rec.json"
        if not os.path.exists(p):
            must(["synth-recording", "--out", p, "--poses", "12", "--seed", "5"])
        return p


def file_state(name, path):
    """An old output that is an input file already made (one run fewer)."""
    return lambda: {name: open(path(), "rb").read()}


def kinds(inp, net):
    """Each kind's old version is a real output of the same kind, from other inputs or options (for the cheap ones,
    one of the shared inputs), so that the old and the new file differ."""
    frame = lambda n: ["--rgb", "%s/pcd%dr.png" % (SCENES, n), "--depth", "%s/pcd%dd.png" % (SCENES, n)]
    tiny = ["--config", inp.tiny, "--dataset", SCENES]
    k = [
        # Old: the predictions of all three scenes; new: those of one frame.
        Kind("predictions", file_state("pred.json", inp.pred),
             lambda o: ["detect"] + frame(5000) + ["--out", o + "/pred.json"], "pred.json", rlimit=600),
        Kind("refined", file_state("refined.json", inp.refined),
             lambda o: ["refine", "--dataset", SCENES, "--in", inp.pred(), "--mu", "0.3",
                        "--out", o + "/refined.json"], "refined.json", rlimit=8000,
             deterministic=False),  # each grasp records the refiner's run time
        Kind("targets", lambda o: ["plan", "--calibration", CALIBRATION, "--in", inp.refined(),
                                   "--pre-grasp-mm", "40", "--out", o + "/targets.json"],
             lambda o: ["plan", "--calibration", CALIBRATION, "--in", inp.refined(), "--pre-grasp-mm", "60",
                        "--out", o + "/targets.json"], "targets.json", rlimit=4000),
        Kind("calibration", lambda o: ["calibrate", "--recording", inp.rec(), "--no-loo", "--out",
                                       o + "/calibration.json"],
             lambda o: ["calibrate", "--recording", inp.rec(), "--out", o + "/calibration.json"],
             "calibration.json", rlimit=2000),
        # Old: a recording of corner observations; new: six rendered views (views/*.png), then the recording.
        Kind("recording", file_state("recording.json", inp.rec),
             lambda o: ["synth-recording", "--poses", "6", "--seed", "2", "--images", o + "/views",
                        "--out", o + "/recording.json"], "recording.json", rlimit=8000),
    ]
    if net:
        k += [
            # A run folder from nothing: config.json, val_ids.json, then at every epoch best.pt (when better),
            # last.pt, log.csv, the plot.
            Kind("checkpoints", lambda: {}, lambda o: ["train"] + tiny + ["--out", o, "--resume"], "last.pt",
                 deterministic=False, rlimit=200000, torch=True),
            # A finished study (both folds in), its report rewritten under another title: report.json, report.md,
            # val_accuracy.png.
            Kind("study report", lambda o: ["study"] + tiny + ["--k", "2", "--out", o, "--title", "old"],
                 lambda o: ["study"] + tiny + ["--k", "2", "--out", o, "--title", "new"], "report.md",
                 rlimit=1500, torch=True),
        ]
    return k


OLD = {}


def old_state(T, kind):
    """The old version of a kind's output folder, made once."""
    if kind.name not in OLD:
        if kind.old.__code__.co_argcount == 0:
            OLD[kind.name] = kind.old()  # a file already made, or nothing
        else:
            d = os.path.join(T, "old", kind.name.replace(" ", "_"))
            must(kind.old(d))
            OLD[kind.name] = read_tree(d)
    return dict(OLD[kind.name])


# ---- kill -------------------------------------------------------------------------------------------------------

def verify(kind, state, old, new, where):
    """Every file is its old or its new version (or, where the new one varies, a complete one); no temporary.
    Returns the files that are new."""
    newer = []
    for r, b in sorted(state.items()):
        if TMP_RE.match(os.path.basename(r)):
            continue
        if r in old and b == old[r]:
            continue
        if r in new and b == new[r]:
            newer.append(r)
        elif complete(r, b):
            # A whole file that is not the reference's bytes: expected where runs differ (training); elsewhere the
            # output is not deterministic, which is worth a note but is not a torn file.
            newer.append(r)
            if kind.deterministic:
                print("note: %s, %s: %s is whole but differs from the reference run" % (kind.name, where, r))
        else:
            bad("%s, %s: %s is neither the old nor a complete new file (%d bytes)" % (kind.name, where, r, len(b)))
    for r in old:
        if r not in state:
            bad("%s, %s: %s disappeared" % (kind.name, where, r))
    return newer


def kill_once(kind, out, how, elapsed, writes):
    """Starts the kind's new command in out and SIGKILLs it: `how` "timed" after a random delay within the run,
    "at a write" as it writes the k-th of its files (k random), seen by polling its open files. Returns
    (killed, files it was writing when the kill landed, when)."""
    proc = subprocess.Popen([GRASP] + kind.new(out), env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t0 = time.time()
    if how == "timed":
        try:
            proc.wait(timeout=random.uniform(0, elapsed * 1.05))
        except subprocess.TimeoutExpired:
            pass
    else:
        k, seen = random.randint(1, max(1, writes)), set()
        while proc.poll() is None and len(seen) < k and time.time() - t0 < 4 * elapsed + 5:
            seen.update(writing_in(proc.pid, out, raw=True))
            time.sleep(0.0002)
    when = time.time() - t0
    if proc.poll() is not None:
        if proc.returncode != 0:
            bad("%s: a run not killed failed (exit %d)" % (kind.name, proc.returncode))
        return False, [], when
    stop(proc)
    writing = writing_in(proc.pid, out)
    proc.kill()
    proc.wait()
    return True, writing, when


def kill_test(T, inp, kind, kills):
    """Old output, a reference run of the new one, then `kills` runs killed at random moments (half timed over the
    whole run, half as one of its files is being written); after each, every file is the old or the whole new one.
    Then the hook GRASP_TEST_KILL_WRITING kills it for sure halfway through writing the target."""
    out = os.path.join(T, "kill", kind.name.replace(" ", "_"))
    old = old_state(T, kind)
    restore(out, old)
    t0 = time.time()
    p = run(kind.new(out))
    elapsed = time.time() - t0
    if not check(p.returncode == 0, "%s: the new output is written (%.1f s)" % (kind.name, elapsed), p.stderr[-500:]):
        return
    new = read_tree(out)
    writes = sum(1 for r in new if old.get(r) != new[r])
    counts = {"before": 0, "during": 0, "between": 0, "after": 0, "finished": 0}
    leftovers = 0
    chain = kind.name == "checkpoints"  # a training run continues (--resume) from whatever the last kill left
    state = {}
    if chain:
        restore(out, {})
    for i in range(kills):
        if chain:
            old = state
        else:
            restore(out, old)
        how = "timed" if i % 2 == 0 else "at a write"
        killed, writing, when = kill_once(kind, out, how, elapsed, writes)
        state = read_tree(out)
        tmps = temporaries(state)
        leftovers += len(tmps)
        newer = verify(kind, state, old, new, "kill %d (%s, %.2f s)" % (i, how, when))
        if not killed:
            counts["finished"] += 1
        elif writing:
            counts["during"] += 1
        elif kind.target in newer:
            counts["after"] += 1
        elif newer:
            counts["between"] += 1
        else:
            counts["before"] += 1
        names = {os.path.basename(r) for r in new}
        for t in tmps:
            m = re.match(r"^\.(.+)\.tmp\d+_\d+$", os.path.basename(t))
            if not (m and m.group(1) in names):
                bad("%s: a left temporary %s is not named after one of the outputs" % (kind.name, t))
            os.remove(os.path.join(out, t))
            state.pop(t)
    print("%s: %d kills: %d before the write, %d during one (of the folder's files), %d between two files, "
          "%d after, %d finished first; %d temporary files left by the kills" %
          (kind.name, kills, counts["before"], counts["during"], counts["between"], counts["after"],
           counts["finished"], leftovers), flush=True)
    # The hook: killed for sure halfway through writing the target.
    old = {} if chain else old
    restore(out, old)
    env = dict(ENV, GRASP_TEST_KILL_WRITING=kind.target)
    h = subprocess.run([GRASP] + kind.new(out), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    state = read_tree(out)
    tmps = temporaries(state)
    if check(h.returncode == -signal.SIGKILL, "%s: killed halfway through writing %s" % (kind.name, kind.target),
             "exit %d" % h.returncode):
        verify(kind, {r: b for r, b in state.items() if r not in tmps}, old, new, "hook")
        check(state.get(kind.target) == old.get(kind.target), "%s: after that kill %s is the old file (%s)" %
              (kind.name, kind.target, "absent" if kind.target not in old else "unchanged"))
        check(not tmps, "%s: and no temporary file is left (it was unnamed: O_TMPFILE)" % kind.name, str(tmps))
    if chain:
        # Whatever a kill left, the run resumes and finishes: every checkpoint left was whole.
        r = run(kind.new(out))
        log = read_tree(out).get("log.csv", b"").decode().split("\n")
        check(r.returncode == 0 and len(log) == TINY["train"]["epochs"] + 2,
              "checkpoints: the run killed halfway through last.pt resumes and finishes its %d epochs" %
              TINY["train"]["epochs"], r.stderr[-500:])


# ---- full disk, read-only, missing folders ----------------------------------------------------------------------

def can_mount():
    return os.environ.get("GRASP_FAULTS_NAMESPACE") == "1"


def mount_tmpfs(d, size="64m"):
    os.makedirs(d, exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=" + size, "tmpfs", d], check=True)
    MOUNTS.append(d)


def umount(d):
    subprocess.run(["umount", d], check=False)
    if d in MOUNTS:
        MOUNTS.remove(d)


def fill(d):
    """Shrinks the tmpfs at d to what it holds and fills what is left: nothing more can be written."""
    st = os.statvfs(d)
    used = (st.f_blocks - st.f_bfree) * st.f_frsize
    subprocess.run(["mount", "-o", "remount,size=%d" % max(used, 4096), d], check=True)
    fd = os.open(os.path.join(d, "filler"), os.O_WRONLY | os.O_CREAT)
    try:
        while os.write(fd, b"\0" * 4096) > 0:
            pass
    except OSError:
        pass
    os.close(fd)
    return {"filler"}


def expect_failure(kind, r, out, old, reason, what, allowed=()):
    """exit 1, the message names an output below out and the reason, the old files untouched, nothing partial."""
    state = {k: v for k, v in read_tree(out).items() if k not in allowed}
    msg = r.stderr.strip().split("\n")[-1] if r.stderr.strip() else ""
    named = re.search(r"error: (%s/[^:]*):" % re.escape(out), msg)
    exact = kind.target if len(read_tree(out)) <= 1 and not old else None
    good = (r.returncode == 1 and named is not None and reason in msg)
    check(good, "%s, %s: exit 1, \"%s\"" % (kind.name, what, msg[:200]), "exit %d: %s" % (r.returncode, r.stderr[-400:]))
    tmps = temporaries(state)
    check(not tmps, "%s, %s: no temporary file left" % (kind.name, what), str(tmps))
    changed = [k for k in old if state.get(k) != old[k]]
    added = [k for k in state if k not in old and k not in tmps]
    check(not changed, "%s, %s: the old output untouched" % (kind.name, what), str(changed))
    partial = [k for k in added if not complete(k, state[k])]
    check(not partial, "%s, %s: no partial file (%d whole file(s) written before the failure)" %
          (kind.name, what, len(added)), str(partial))
    del exact


def disk_test(T, inp, ks):
    for kind in ks:
        old = old_state(T, kind)
        if can_mount():
            out = os.path.join(T, "full", kind.name.replace(" ", "_"))
            mount_tmpfs(out)
            try:
                restore(out, old)
                allowed = fill(out)
                r = run(kind.new(out))
                expect_failure(kind, r, out, old, "No space left on device", "full disk (tmpfs)", allowed)
            finally:
                umount(out)
        # The injected failure: files may not grow beyond kind.rlimit bytes (write() then fails with EFBIG). Where
        # the tmpfs ran, on one output of each way of writing (JSON text, images, libtorch archives) only.
        if can_mount() and kind.name not in ("predictions", "recording", "checkpoints"):
            continue
        out = os.path.join(T, "rlimit", kind.name.replace(" ", "_"))
        restore(out, old)

        def limit(n=kind.rlimit):
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (n, n))

        r = run(kind.new(out), preexec=limit)
        expect_failure(kind, r, out, old, "File too large", "files limited to %d bytes" % kind.rlimit)
    if not can_mount():
        print("skip: the tmpfs (full disk) part: mounting is not allowed here (not root, or unshare refused)")


def readonly_test(T, inp, ks):
    by = {k.name: k for k in ks}
    os.chmod(T, 0o755)  # nobody reads the inputs and the binary's folder
    for kind in ks:
        old = old_state(T, kind)
        if can_mount():
            out = os.path.join(T, "ro", kind.name.replace(" ", "_"))
            mount_tmpfs(out)
            try:
                restore(out, old)
                subprocess.run(["mount", "-o", "remount,ro", out], check=True)
                r = run(kind.new(out))
                expect_failure(kind, r, out, old, "Read-only file system", "read-only file system")
            finally:
                umount(out)
    setpriv = shutil.which("setpriv") and os.geteuid() == 0
    if setpriv:
        for name in ("predictions", "checkpoints"):
            if name not in by:
                continue
            kind = by[name]
            old = old_state(T, kind)
            out = os.path.join(T, "perm", kind.name.replace(" ", "_"))
            restore(out, old)
            for d, _, _ in os.walk(T):
                os.chmod(d, 0o755)  # readable by all, writable by root only
            r = run(kind.new(out), user="nobody")
            expect_failure(kind, r, out, old, "Permission denied", "folder not writable by its user (setpriv nobody)")
    elif os.geteuid() != 0:
        kind = by["predictions"]
        out = os.path.join(T, "perm", "predictions")
        restore(out, old_state(T, kind))
        os.chmod(out, 0o555)
        r = run(kind.new(out))
        os.chmod(out, 0o755)
        expect_failure(kind, r, out, read_tree(out), "Permission denied", "folder without write permission")
    if not can_mount():
        print("skip: the read-only file system part: mounting is not allowed here")
    if not setpriv:
        print("skip: the unprivileged-user part (needs root and setpriv)")
    # A missing output folder is created, however deep.
    kind = by["predictions"]
    deep = os.path.join(T, "missing", "a", "b", "c")
    r = run(kind.new(deep))
    check(r.returncode == 0 and complete("pred.json", read_tree(deep).get("pred.json", b"")),
          "predictions: a missing output folder is created (a/b/c)", r.stderr[-300:])
    # One that cannot be: below a regular file. exit 1 naming the path.
    blocker = os.path.join(T, "blocker")
    with open(blocker, "w") as f:
        f.write("a file, not a folder\n")
    for name, args in (("predictions", kind.new(blocker + "/sub")),
                       ("a training run folder", ["train", "--config", inp.tiny, "--dataset", SCENES,
                                                   "--out", blocker + "/run"] if "checkpoints" in by else None),
                       ("a data set", ["synth", "--count", "1", "--out", blocker + "/scenes"])):
        if args is None:
            continue
        r = run(args)
        msg = r.stderr.strip().split("\n")[-1] if r.stderr.strip() else ""
        check(r.returncode == 1 and blocker + "/" in msg and "Not a directory" in msg,
              "%s below a regular file: exit 1, \"%s\"" % (name, msg[:160]), "exit %d" % r.returncode)
        with open(blocker) as f:
            check(f.read() == "a file, not a folder\n", "%s below a regular file: the file untouched" % name)


# ---- concurrency ------------------------------------------------------------------------------------------------

def concurrent_test(T, inp):
    # 1. The same file names: two data sets of different seeds rendered into one folder at once, twice over.
    ref = {}
    for seed in (1, 2):
        d = os.path.join(T, "ref%d" % seed)
        must(["synth", "--out", d, "--count", "4", "--seed", str(seed)])
        ref[seed] = read_tree(d)
    for rnd in range(1):
        shared = os.path.join(T, "same%d" % rnd)
        ps = [subprocess.Popen([GRASP, "synth", "--out", shared, "--count", "4", "--seed", str(s)], env=ENV,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for s in (1, 2)]
        rcs = [p.wait() for p in ps]
        state = read_tree(shared)
        mixed = [r for r, b in state.items() if b != ref[1].get(r) and b != ref[2].get(r)]
        origin = {s: sum(1 for r, b in state.items() if b == ref[s].get(r)) for s in (1, 2)}
        check(rcs == [0, 0] and not mixed and set(state) == set(ref[1]) | set(ref[2]),
              "same names, round %d: all %d files whole, %d from run 1 and %d from run 2 (none torn or mixed)" %
              (rnd + 1, len(state), origin[1], origin[2]), "exit %s, mixed %s" % (rcs, mixed[:5]))
        check(not temporaries(state), "same names, round %d: no temporary file left" % (rnd + 1))
    # 2. Different names in one folder: scenes 5000-5003 and 6000-6003 at once.
    both = os.path.join(T, "different")
    d = os.path.join(T, "refb")
    must(["synth", "--out", d, "--count", "4", "--seed", "2", "--first-id", "6000"])
    refb = read_tree(d)
    ps = [subprocess.Popen([GRASP, "synth", "--out", both, "--count", "4", "--seed", str(s), "--first-id", str(f)],
                           env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for s, f in ((1, 5000), (2, 6000))]
    rcs = [p.wait() for p in ps]
    state = read_tree(both)
    shared_names = set(ref[1]) & set(refb)  # z.txt, scene.json, intrinsics.json: written by both
    own = [r for r in state if r not in shared_names]
    wrong = [r for r in own if state[r] != ref[1].get(r, refb.get(r))]
    either = [r for r in shared_names if state.get(r) not in (ref[1].get(r), refb.get(r))]
    check(rcs == [0, 0] and not wrong and not either and set(state) == set(ref[1]) | set(refb),
          "different names: each run's %d own files are its own, whole; the %d both write are one run's" %
          (len(own) // 2, len(shared_names)), "wrong %s, %s" % (wrong[:5], either))
    # 3. One file rewritten by four runs at once (two versions) while a reader reads it: every read is a whole file.
    target = os.path.join(T, "one", "recording.json")
    refs = set()
    for seed in (1, 2):
        must(["synth-recording", "--poses", "12", "--seed", str(seed), "--out", target])
        with open(target, "rb") as f:
            refs.add(f.read())
    procs = [subprocess.Popen([GRASP, "synth-recording", "--poses", "12", "--seed", str(1 + k % 2), "--out", target],
                              env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for k in range(4)]
    reads, torn = 0, 0
    while any(p.poll() is None for p in procs):
        with open(target, "rb") as f:
            b = f.read()
        reads += 1
        torn += b not in refs
        time.sleep(0.0005)
    rcs = [p.wait() for p in procs]
    state = read_tree(os.path.dirname(target))
    check(rcs == [0] * 4 and torn == 0 and state.get("recording.json") in refs and len(state) == 1,
          "one file, 4 runs writing it at once: %d reads while they ran, %d torn; the file ends as one run's"
          % (reads, torn), "exit %s, files %s" % (rcs, sorted(state)))


# ---- main -------------------------------------------------------------------------------------------------------

MOUNTS = []


def main():
    if ("disk" in MODE or "readonly" in MODE) and os.geteuid() == 0 and os.environ.get("GRASP_FAULTS_NAMESPACE") is None:
        # Mounts in a private mount namespace: they vanish with this process, however it ends.
        probe = subprocess.run(["unshare", "--mount", "--propagation", "private", "true"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL) if shutil.which("unshare") else None
        if probe is not None and probe.returncode == 0:
            os.environ["GRASP_FAULTS_NAMESPACE"] = "1"
            os.execvp("unshare", ["unshare", "--mount", "--propagation", "private", sys.executable] + sys.argv)
        os.environ["GRASP_FAULTS_NAMESPACE"] = "0"
    random.seed(int(os.environ.get("GRASP_FAULTS_SEED", str(int(time.time())))))
    T = tempfile.mkdtemp(prefix="grasp_faults_")
    t0 = time.time()
    try:
        net = has_network()
        if not net:
            print("skip: checkpoints and study reports: this build has no network (GRASP_WITH_TORCH=OFF)")
        inp = Inputs(T)
        ks = kinds(inp, net)
        for mode in MODE.split("+"):
            if mode == "kill":
                for kind in ks:
                    kill_test(T, inp, kind, int(os.environ.get("GRASP_FAULTS_KILLS", "4")))
            elif mode == "disk":
                disk_test(T, inp, ks)
            elif mode == "readonly":
                readonly_test(T, inp, ks)
            elif mode == "concurrent":
                concurrent_test(T, inp)
            else:
                bad("unknown mode " + mode)
    except Exception as e:  # a setup step failed
        bad("%s: %s" % (type(e).__name__, e))
    finally:
        for d in list(MOUNTS):
            umount(d)
        shutil.rmtree(T, ignore_errors=True)
    print("%s: %d passed, %d failed in %.0f s" % (MODE, passed, failed, time.time() - t0))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
