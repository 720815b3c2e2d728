#!/usr/bin/python3
"""MPI: at 2 ranks, history.csv and probes.csv equal the serial run to a
relative 1e-10 (per column, relative to the column's largest magnitude, so
that entries near zero are compared at the column's scale), for bar-spall
(through fracture) and beam-vibration (the coarse half beam, elastic).
Each node sums its forces in the same order on any partition (joints across
ranks are computed on both sides), so the dynamics agree to round-off; only
the global sums of the energies are added in another order."""
import numpy as np
import fdemtest as T

cases = {
    "bar-spall": ["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_output_interval", "0",
                  "-fdem_progress_interval", "0", "-fdem_probes", "tip", "-fdem_probe_tip", "0.0101,0.002"],
    "beam-vibration": ["-options_file", "tests/integration/beam_half.opts", "-fdem_mesh_parameters", "nx=100",
                       "-ts_max_time", "1e-3", "-fdem_output_interval", "2e-4", "-fdem_write_fields", "1"],
}
for name, args in cases.items():
    _, serial = T.run(args)
    _, par = T.run(args, ranks=2)
    for f in ["history.csv", "probes.csv"]:
        a, b = T.csv(serial + "/" + f), T.csv(par + "/" + f)
        T.check(a.shape == b.shape, "%s %s: same rows (%d, %d)" % (name, f, a.shape[0], b.shape[0]))
        worst, col = 0.0, ""
        for n in a.dtype.names:
            scale = abs(a[n]).max()
            if scale > 0:
                d = abs(a[n] - b[n]).max() / scale
                if d > worst:
                    worst, col = d, n
        T.check(worst <= 1e-10, "%s %s: largest relative difference %.2e (%s)" % (name, f, worst, col or "-"))
    h = T.csv(serial + "/history.csv")
    if name == "bar-spall":
        T.check(h["broken_joints"][-1] > 0, "bar-spall broke (%d joints) in both runs" % h["broken_joints"][-1])
T.finish()
