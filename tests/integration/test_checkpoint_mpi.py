#!/usr/bin/python3
"""Checkpoint and restart at 2 ranks (see test_checkpoint.py): continued from a
checkpoint, history.csv and probes.csv are byte for byte the uninterrupted
run's when the partition is the same in both runs (-petscpartitioner_type
simple; PTScotch's partitions vary between runs, which changes the energy sums
in their last digit). A 1-rank checkpoint continued on 2 ranks agrees with the
1-rank run to round-off (1e-10 of each column's scale, as test_mpi: the forces
are summed in the same order on any partition, only the global energy sums are
added in another order) before fracture."""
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


compare_restart("2 ranks", 2, SIMPLE)

# 1-rank checkpoint continued on 2 ranks: round-off before fracture (joints damaged from 11.6 us).
args = BASE + ["-fdem_write_fields", "0"]
_, whole1 = T.run(args + ["-ts_max_time", "1.15e-5"])
_, out = T.run(args + ["-fdem_checkpoint_interval", "5e-6", "-ts_max_time", "6e-6"])
T.run(args + ["-fdem_restart", os.path.join(out, checkpoints(out)[0]), "-ts_max_time", "1.15e-5"], out=out, ranks=2)
a, b = T.csv(whole1 + "/history.csv"), T.csv(out + "/history.csv")
T.check(len(a) == len(b) and len(a) > 200 and np.array_equal(a["step"], b["step"]), "1 -> 2 ranks: the same %d history rows" % len(b))
worst = max(abs(a[c] - b[c]).max() / abs(a[c]).max() for c in a.dtype.names if abs(a[c]).max() > 0)
T.check(worst <= 1e-10 and b["damaged_joints"].max() == 0, "1 -> 2 ranks: largest relative difference %.2e before fracture" % worst)
T.finish()
