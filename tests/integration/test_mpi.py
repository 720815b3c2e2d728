#!/usr/bin/python3
"""MPI: at 2 ranks, history.csv and probes.csv equal the serial run to a
relative 1e-10 (per column, relative to the column's largest magnitude, so
that entries near zero are compared at the column's scale), for bar-spall
(through fracture), beam-vibration (the coarse half beam, elastic) and the
short beam impact (contact and fracture, fragments crossing the rank boundary).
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
    # contact (projectile on glass, crack faces, fragments) and fracture, across the rank boundary
    "beam-short": ["-options_file", "tests/integration/beam_short.opts", "-ts_max_time", "4e-5",
                   "-fdem_write_fields", "0", "-fdem_progress_interval", "0"],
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
    hp = T.csv(par + "/history.csv")
    if name != "beam-vibration":
        T.check(h["broken_joints"][-1] > 0 and h["broken_joints"][-1] == hp["broken_joints"][-1],
                "%s: %d joints broken in serial, %d at 2 ranks" % (name, h["broken_joints"][-1], hp["broken_joints"][-1]))
# Constraint codes are reduced onto their owners over the section SF: on C2
# mesh A at 2 ranks a mix-up of local and global offsets there once fixed
# random projectile nodes (kinetic energy 5-7% low, depending on the partition).
args = ["-options_file", "examples/beam-cone/beam-cone.opts", "-ts_max_steps", "1", "-fdem_write_fields", "0"]
_, serial = T.run(args)
for attempt in range(3):  # the partitioner is not deterministic: try a few partitions
    _, par = T.run(args, ranks=2)
    k1, k2 = T.csv(serial + "/history.csv")["kinetic"][0], T.csv(par + "/history.csv")["kinetic"][0]
    T.check(abs(k2 / k1 - 1) < 1e-12, "C2 mesh A initial kinetic energy %.10e J serial, %.10e J at 2 ranks (try %d)" % (k1, k2, attempt + 1))
T.finish()
