#!/usr/bin/python3
"""Checkpoint and restart of the state the newer parts of the model carry over
between steps (docs/OUTPUT.md "checkpoint_NNNNNNNN.h5", format 2):

- mixed mode (fs > 0, decision 5): each joint's dissipation is accumulated step by
  step from the opening and slip of its points at the last accepted step. The case is
  test_mixed_mode_energy's sheared bar (bar-spall pulled apart while its ends are
  sheared), checkpointed at 2.4 us while damage grows (11 damaged, 2 broken joints,
  a quarter of the final fracture energy; the dissipation grows in every step around
  the checkpoint's, so the first step after the restart starts from the committed
  gaps) and restarted: its history.csv must be the
  uninterrupted run's byte for byte, at 1 rank and at 2 ranks (the joints shared by
  the ranks take the owner's values). Bit-identical is the right tolerance: a
  restart that loses the accumulated dissipation starts fracture_dissipated again
  from the Mode-I formula's scale, one that loses the committed gaps counts the
  whole opening since the reference state as this step's increment;
- the energy-balance check measures the change of every energy term from step 0
  (the energy that has changed form): beam-short at 1.5 x the critical step, which
  the check stops at 9.6 us, restarted from 5 us must stop at the same step with the
  same sentence (if the restart lost the energies of step 0 it would measure the
  error against the whole energy, 80 times larger, and run on);
- a checkpoint of the older format 1 is refused with a sentence naming both formats."""
import os
import shutil

import fdemtest as T
from fdemtest import SIMPLE, same_bytes, checkpoints

MIXED = ["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_bar_shear_strength", "17.9e6",
         "-fdem_output_interval", "0", "-fdem_write_fields", "0", "-fdem_progress_interval", "0", "-fdem_energy_tolerance", "0",
         "-fdem_bar_initial_velocity", "-1,-3", "-fdem_bar_initial_velocity_gradient", "100,0,300,0",
         "-fdem_left_velocity", "-1,-3", "-fdem_right_velocity", "1,3"]


def first_error(p, out):
    """The energy check's sentence, the output directory it names left out."""
    line = next((l for l in (p.stdout + p.stderr).splitlines() if "Energy balance broken" in l), "")
    return line.replace(out, "OUT")[line.find("Energy"):]


for ranks in [1, 2]:
    label = "mixed mode, %d rank(s)" % ranks
    args = MIXED + (SIMPLE if ranks > 1 else [])
    _, whole = T.run(args, ranks=ranks)
    _, out = T.run(args + ["-fdem_checkpoint_interval", "2.4e-6"], ranks=ranks)
    ck = os.path.join(out, checkpoints(out)[0])
    T.run(args + ["-fdem_restart", ck], out=out, ranks=ranks)
    h = T.csv(whole + "/history.csv")
    k = h["time"].searchsorted(2.4e-6)
    T.check(h["damaged_joints"][k] > h["broken_joints"][k] > 0 and 0.2 < h["fracture_dissipated"][k] / h["fracture_dissipated"][-1] < 0.8
            and h["broken_joints"][-1] > h["broken_joints"][k],
            "%s: at the checkpoint (%s) %d joints damaged, %d broken, %.2f of the final fracture energy; %d broken at the end"
            % (label, os.path.basename(ck), h["damaged_joints"][k], h["broken_joints"][k], h["fracture_dissipated"][k] / h["fracture_dissipated"][-1], h["broken_joints"][-1]))
    T.check(same_bytes(whole + "/history.csv", out + "/history.csv"), "%s: restarted history.csv bit-identical to the uninterrupted run's (%d rows)" % (label, len(h)))
    if ranks == 1:
        old_format = os.path.join(T.temporary_dir(), "format1.h5")
        shutil.copy(ck, old_format)

# The energy-balance check after a restart: the same stop, at the same step.
UNSTABLE = ["-options_file", "tests/integration/beam_short.opts", "-fdem_write_fields", "0", "-fdem_progress_interval", "0",
            "-fdem_dt_fraction", "1.5", "-fdem_allow_unstable_dt", "-ts_max_time", "2e-5"]
p_whole, whole = T.run(UNSTABLE, expect_ok=False)
p_ck, out = T.run(UNSTABLE + ["-fdem_checkpoint_interval", "5e-6"], expect_ok=False)
cks = checkpoints(out)
T.check(p_whole.returncode != 0 and first_error(p_whole, whole) and len(cks) == 1, "beam-short at 1.5 x the critical step is stopped: %s" % first_error(p_whole, whole)[:100])
p, _ = T.run(UNSTABLE + ["-fdem_restart", os.path.join(out, cks[0])], out=out, expect_ok=False)
T.check(p.returncode == p_whole.returncode and first_error(p, out) == first_error(p_whole, whole) and same_bytes(whole + "/history.csv", out + "/history.csv"),
        "restarted from %s it stops at the same step with the same sentence and history (exit %d)" % (cks[0], p.returncode))

# A checkpoint of format 1 (the one before the joints' mixed-mode state): refused with a sentence.
import h5py
import numpy as np
with h5py.File(old_format, "r+") as f:  # the same string type as PETSc's (fixed length, null-terminated)
    f.attrs.get_id("format").write(np.array(b"impact checkpoint 1", dtype="S20"))
p, _ = T.run(MIXED + ["-ts_max_time", "1e-8", "-fdem_restart", old_format], expect_ok=False)
line = next((l for l in (p.stdout + p.stderr).splitlines() if "format" in l), "")
T.check(p.returncode != 0 and 'format "impact checkpoint 1", this one reads "impact checkpoint 2"' in line, "a format-1 checkpoint is refused: %s" % line[line.find("ERROR:") + 7:][:200])
T.finish()
