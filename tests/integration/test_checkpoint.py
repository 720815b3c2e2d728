#!/usr/bin/python3
"""Checkpoint and restart (docs/OUTPUT.md), 1 rank: a run continued from a
checkpoint writes the same history.csv and probes.csv, byte for byte, as the
run that was never interrupted, and its fields.h5 keeps the earlier steps and
appends the later ones (the XDMF files and fragment files equal the
uninterrupted run's). The case is the short beam impact (contact from 8.6 us,
joints damaged from 11.6 us, broken from 18 us): the checkpoint at 15 us holds
damaged joints, touching contact pairs and the contact search, and the
restarted run goes on through the first breaks. Bit-identical is the right
tolerance: the restart takes back every number the dynamics carry over (state,
damage, energy sums, search list, the scheme's cached acceleration), so any
difference is a missing piece of state. A checkpoint of another mesh, other
material options, another time step, or a file that is no checkpoint is
refused, and so is a fresh run into a directory holding checkpoints."""
import os
import signal
import subprocess
import time

import numpy as np
import fdemtest as T

BASE = ["-options_file", "tests/integration/beam_short.opts", "-fdem_progress_interval", "0"]
SIMPLE = ["-petscpartitioner_type", "simple"]


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def rows(path):
    with open(path) as f:
        return sum(1 for _ in f) - 1


def checkpoints(out):
    return sorted(n for n in os.listdir(out) if n.startswith("checkpoint_") and n.endswith(".h5"))


def compare_restart(label, ranks, extra, fields=False):
    args = BASE + extra + (["-fdem_write_fields", "1"] if fields else ["-fdem_write_fields", "0"])
    _, whole = T.run(args, ranks=ranks)
    # The checkpointed run goes to the end too: the restart must drop its later rows and fields.
    _, out = T.run(args + ["-fdem_checkpoint_interval", "7.5e-6"], ranks=ranks)
    T.check(same_bytes(whole + "/history.csv", out + "/history.csv"), "%s: writing checkpoints leaves history.csv unchanged" % label)
    cks = checkpoints(out)
    T.check(len(cks) == 2, "%s: checkpoints at 7.5 and 15 us: %s" % (label, " ".join(cks)))
    p, _ = T.run(args + ["-fdem_restart", os.path.join(out, cks[-1])], out=out, ranks=ranks)
    for f in ["history.csv", "probes.csv"]:
        T.check(same_bytes(whole + "/" + f, out + "/" + f), "%s: restarted %s bit-identical to the uninterrupted run's (%d rows)" % (label, f, rows(whole + "/" + f)))
    h = T.csv(out + "/history.csv")
    k = np.searchsorted(h["time"], 1.5e-5)
    T.check(h["damaged_joints"][k] > 0 and h["contact"][k] > 0 and h["broken_joints"][-1] > h["broken_joints"][k],
            "%s: the checkpoint holds %d damaged joints and contact, the restart breaks %d joints" % (label, h["damaged_joints"][k], h["broken_joints"][-1]))
    if fields:
        import h5py
        with h5py.File(whole + "/fields.h5", "r") as a, h5py.File(out + "/fields.h5", "r") as b:
            sa, sb = sorted(a["steps"].keys()), sorted(b["steps"].keys())
            T.check(sa == sb, "%s: fields.h5 steps kept and appended: %s" % (label, " ".join(sb)))
            last = sa[-1]
            T.check(np.array_equal(a["steps"][last]["coordinates"][:], b["steps"][last]["coordinates"][:]), "%s: last field output identical" % label)
        for x in ["fields.xdmf", "joints.xdmf"]:
            T.check(same_bytes(whole + "/" + x, out + "/" + x), "%s: %s identical" % (label, x))
        frag = sorted(n for n in os.listdir(out) if n.startswith("fragments_"))
        T.check(frag == sorted(n for n in os.listdir(whole) if n.startswith("fragments_")), "%s: the same fragments files (%d)" % (label, len(frag)))
    return whole


whole1 = compare_restart("1 rank", 1, [], fields=True)

# Refusals: another mesh, other material options, another step, a damaged file; a fresh run over checkpoints.
args = BASE + ["-fdem_write_fields", "0"]
_, out = T.run(args + ["-fdem_checkpoint_interval", "5e-6", "-ts_max_time", "6e-6"])
# Refusals: another mesh, other material options, another step; a fresh run over checkpoints.
ck = os.path.join(out, checkpoints(out)[0])  # at 5 us
short = ["-ts_max_time", "1e-8"]
for what, extra, words in [("another mesh", ["-fdem_mesh_size_factor", "1.3"], "mesh with"),
                           ("another tensile strength", ["-fdem_glass_tensile_strength", "31e6"], "other material, joint"),
                           ("another time step", ["-fdem_dt_fraction", "0.4"], "time step of"),
                           ("a damaged file", [], "not a checkpoint")]:
    d = T.temporary_dir()
    path = ck
    if what == "a damaged file":
        path = os.path.join(d, "bad.h5")
        with open(path, "w") as f:
            f.write("not hdf5")
    p, _ = T.run(args + short + extra + ["-fdem_restart", path], out=d, expect_ok=False)
    T.check(p.returncode != 0 and (words in p.stdout + p.stderr or (what == "a damaged file" and "Cannot open" in p.stdout + p.stderr)),
            "a checkpoint of %s is refused: %s" % (what, next((l for l in (p.stdout + p.stderr).splitlines() if "checkpoint" in l.lower() or "Cannot" in l), "-")[:160]))
p, _ = T.run(args + short, out=out, expect_ok=False)
T.check(p.returncode != 0 and "holds checkpoints" in p.stderr + p.stdout, "a fresh run into a directory with checkpoints is refused")
T.finish()
