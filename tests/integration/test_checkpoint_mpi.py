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
import numpy as np
import fdemtest as T
from fdemtest import SIMPLE, checkpoints
from checkpointtest import BASE, compare_restart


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
