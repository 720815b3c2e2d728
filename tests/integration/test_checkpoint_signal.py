#!/usr/bin/python3
"""SIGTERM (docs/OUTPUT.md): a running job stops after the step under way with
a checkpoint, closes its outputs and exits non-zero with one line naming the
checkpoint; restarting from it gives the uninterrupted run's history.csv and
probes.csv byte for byte. At 2 ranks only one rank gets the signal: the flag
is reduced over the ranks, and every rank stops at the same step."""
import os
import signal
import subprocess
import time

import fdemtest as T
from fdemtest import SIMPLE, same_bytes, checkpoints

# To 12 us (contact from 8.6 us, the first damaged joints): the signal comes at about 5 us.
BASE = ["-options_file", "tests/integration/beam_short.opts", "-fdem_progress_interval", "0", "-ts_max_time", "1.2e-5"]


def sigterm_run(ranks, extra, whole):
    """Start a run, SIGTERM one process once it is stepping, restart from its checkpoint."""
    out = T.temporary_dir()
    cmd = [T.IMPACT] + BASE + extra + ["-fdem_write_fields", "0", "-fdem_progress_interval", "500", "-fdem_output_dir", out]
    if ranks > 1:
        cmd = [T.MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-n", str(ranks)] + cmd
    p = subprocess.Popen(cmd, cwd=T.ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen, step_seen = [], 0
    for line in p.stdout:
        seen.append(line)
        if line.startswith("step") and int(line.split()[1]) >= 2000:
            step_seen = int(line.split()[1])
            break
    target = p.pid
    if ranks > 1:  # one rank only: the others learn of it through the reduced flag
        kids = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout.split()
        target = int(kids[0]) if kids else p.pid
    t0 = time.time()
    os.kill(target, signal.SIGTERM)
    rest = p.stdout.read()
    p.wait()
    waited = time.time() - t0
    seen.append(rest)
    text = "".join(seen)
    stopped = [l for l in text.splitlines() if l.startswith("Stopped by SIGTERM")]
    cks = checkpoints(out)
    label = "SIGTERM at %d rank(s)" % ranks
    T.check(p.returncode != 0 and len(stopped) == 1 and len(cks) == 1 and cks[0] in stopped[0],
            "%s: exit %d, one line naming %s" % (label, p.returncode, cks[0] if cks else "no checkpoint"))
    if not cks:
        return
    stop_step = int(cks[0][len("checkpoint_"):-3])
    # Progress lines come every 500 steps: none after the one seen means it stopped within those steps
    # (a step takes 0.4 ms: the signal arrives a step or two after the line).
    T.check(step_seen <= stop_step < step_seen + 500 and "step     %d" % (step_seen + 500) not in text,
            "%s: stopped at step %d (progress line at %d), %.2f s after the signal" % (label, stop_step, step_seen, waited))
    T.run(BASE + extra + ["-fdem_write_fields", "0", "-fdem_restart", os.path.join(out, cks[0])], out=out, ranks=ranks)
    for f in ["history.csv", "probes.csv"]:
        T.check(same_bytes(whole + "/" + f, out + "/" + f), "%s: restarted %s bit-identical to the uninterrupted run's" % (label, f))


_, whole = T.run(BASE + ["-fdem_write_fields", "0"])
sigterm_run(1, [], whole)
_, whole2 = T.run(BASE + SIMPLE + ["-fdem_write_fields", "0"], ranks=2)
sigterm_run(2, SIMPLE, whole2)
T.finish()
