#!/usr/bin/python3
"""Output errors (docs/OUTPUT.md): a write that fails (here the file size
limit, `ulimit -f 200` with SIGXFSZ ignored, as a full disk) stops the run
with a non-zero exit and one sentence naming the file and the reason, for
history.csv, fields.h5 and a checkpoint; an empty -fdem_output_dir is refused
(it would write into /); a fresh run into a directory holding an earlier run's
output removes exactly the files this program writes (a stale joints.xdmf
would point at datasets that no longer exist) and nothing else."""
import os
import subprocess

import fdemtest as T

BASE = ["-options_file", "tests/integration/beam_short.opts", "-fdem_progress_interval", "0"]


def limited(args, out):
    """impact with a 200 kB file size limit; the MPI runtime keeps its data in memory (PMIx gds=hash)."""
    cmd = " ".join([T.IMPACT] + args + ["-fdem_output_dir", out])
    env = dict(os.environ, PMIX_MCA_gds="hash")
    return subprocess.run(["bash", "-c", "trap '' XFSZ; ulimit -f 200; exec " + cmd], cwd=T.ROOT, capture_output=True, text=True, env=env, timeout=300)


def first_error(p):
    lines = [l for l in (p.stdout + p.stderr).splitlines() if "PETSC ERROR" in l and "----" not in l]
    return lines[1].split("ERROR: ", 1)[1] if len(lines) > 1 else ""


for what, extra, name in [("history.csv", ["-fdem_write_fields", "0", "-fdem_history_interval", "1"], "history.csv"),
                          ("fields.h5", ["-fdem_write_fields", "1"], "fields.h5"),
                          ("a checkpoint", ["-fdem_write_fields", "0", "-fdem_checkpoint_interval", "5e-6"], "checkpoint_")]:
    out = T.temporary_dir()
    p = limited(BASE + extra, out)
    msg = first_error(p)
    T.check(p.returncode != 0 and name in msg and "File too large" in msg and "Summary: output" not in p.stdout,
            "a full disk while writing %s: exit %d, '%s'" % (what, p.returncode, msg))
    if what == "history.csv":
        # Every row is flushed when written: the file ends with a whole row.
        with open(os.path.join(out, "history.csv"), "rb") as f:
            data = f.read()
        T.check(len(data) > 0 and data.count(b"\n") > 100, "history.csv keeps the %d rows written before the disk was full" % (data.count(b"\n") - 1))

p, _ = T.run(BASE + ["-ts_max_steps", "2"], out="", expect_ok=False)
T.check(p.returncode != 0 and "-fdem_output_dir is empty" in first_error(p), "-fdem_output_dir \"\" is refused: '%s'" % first_error(p))

# A fresh run over an earlier run's output.
out = T.temporary_dir()
stale = ["history.csv", "probes.csv", "fields.h5", "fields.xdmf", "joints.xdmf", "fragments_00001234.csv"]
keep = ["notes.txt", "fragments_final.csv", "history.csv.bak", "my.xdmf"]
for n in stale + keep:
    with open(os.path.join(out, n), "w") as f:
        f.write("earlier run\n")
p, _ = T.run(BASE + ["-ts_max_steps", "2", "-fdem_write_fields", "0"], out=out)
left = set(os.listdir(out))
T.check(all(n in left for n in keep), "files of other programs are kept: %s" % " ".join(sorted(set(keep) & left)))
T.check(not any(n in left for n in ["fields.h5", "fields.xdmf", "joints.xdmf", "fragments_00001234.csv"]), "the earlier run's fields, XDMF and fragments are removed")
with open(os.path.join(out, "history.csv")) as f:
    T.check(f.readline().startswith("step,time,"), "history.csv is the new run's")
T.check("Removed 6 output file(s) of an earlier run" in p.stdout, "the removal is reported")
T.finish()
