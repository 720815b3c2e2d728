#!/usr/bin/python3
"""Shortened, coarse versions of the paper's beam impact cases (CASES.md C1,
C2): a 200 mm x 20 mm glass beam, ends clamped, 1 mm elements at mid-span, a
steel disc (r = 25 mm) from above.

C1 (0.5 m/s, 150 us): the FEM-DEM point-A displacement history agrees with
the same mesh run as shared-node continuum FEM within 5% of its peak, and the
glass stays essentially intact: no joint breaks and the fracture energy is
below 1e-4 of the impact energy.

C2 (5.85 m/s, 80 us): cracks start at the contact zone (the first damaged
joints lie within 2 mm of the contact point, below it); inclined cracks run
down and outward on both sides (the cone): the broken joints at 3-25 mm from
the axis and 2-12 mm deep, at least 10 on each side, lie on lines going down
with the distance from the axis, 10-60 degrees below the surface. At 0.5 m/s
on the same mesh no more than 5 joints break (C1 above: checked as 0)."""
import h5py
import numpy as np
import fdemtest as T

BASE = ["-options_file", "tests/integration/beam_short.opts", "-fdem_progress_interval", "0"]
KE0 = 0.5 * 7800 * np.pi * 0.025 ** 2 * 0.5 ** 2

# C1: FEM-DEM against continuum FEM on the same mesh.
runs = {}
for disc in ["fdem", "fem"]:
    extra = [] if disc == "fdem" else ["-fdem_glass_tensile_strength", "0", "-fdem_glass_fracture_energy", "0"]
    _, out = T.run(BASE + ["-fdem_projectile_initial_velocity", "0,-0.5", "-fdem_glass_discretisation", disc,
                           "-ts_max_time", "1.5e-4", "-fdem_write_fields", "0"] + extra)
    runs[disc] = out
a, b = T.csv(runs["fdem"] + "/probes.csv"), T.csv(runs["fem"] + "/probes.csv")
ub = np.interp(a["time"], b["time"], b["A_uy"])
err = abs(a["A_uy"] - ub).max() / abs(ub).max()
T.check(abs(ub).max() > 1e-6 and err < 0.05, "C1: point A displacement (peak %.3e m) FEM-DEM vs FEM: max difference %.2f%% of the peak" % (abs(ub).max(), 100 * err))
h = T.csv(runs["fdem"] + "/history.csv")
T.check(h["broken_joints"][-1] == 0 and h["fracture_dissipated"][-1] < 1e-4 * KE0,
        "C1: glass intact: %d broken joints, %d damaged, fracture energy %.2e of the impact energy" %
        (h["broken_joints"][-1], h["damaged_joints"][-1], h["fracture_dissipated"][-1] / KE0))
T.check(h["broken_joints"][-1] <= 5, "C2 at 0.5 m/s: %d joints broken (<= 5)" % h["broken_joints"][-1])

# C2: where cracks start, and the cone.
times = ",".join("%ge-6" % i for i in list(range(1, 21)) + [40, 60, 80])
_, out = T.run(BASE + ["-ts_max_time", "8e-5", "-fdem_output_times", times])
with h5py.File(out + "/fields.h5", "r") as f:
    steps = sorted(f["steps"].keys())
    first = None
    for s in steps:
        if "joints" in f["steps"][s]:
            first = f["steps"][s]
            break
    mid = first["joints/coordinates"][:].reshape(-1, 2, 2).mean(axis=1)
    T.check(np.all(np.hypot(mid[:, 0], mid[:, 1]) < 2e-3) and np.all(mid[:, 1] <= 0),
            "C2: first damage at t = %.1f us, at %s mm (contact zone)" % (1e6 * float(np.ravel(first.attrs["time"])[0]), np.round(1e3 * mid, 2).tolist()))
    last = f["steps"][steps[-1]]
    mid = last["joints/coordinates"][:].reshape(-1, 2, 2).mean(axis=1)
    dmg = last["joints/damage"][:].ravel()
broken = mid[dmg >= 1]
for side, name in [(-1, "left"), (1, "right")]:
    sel = (np.sign(broken[:, 0]) == side) & (abs(broken[:, 0]) > 0.003) & (abs(broken[:, 0]) < 0.025) & (broken[:, 1] < -0.002) & (broken[:, 1] > -0.012)
    slope = np.polyfit(abs(broken[sel, 0]), broken[sel, 1], 1)[0] if sel.sum() > 2 else 0.0
    angle = np.degrees(np.arctan(-slope))
    T.check(sel.sum() >= 10 and 10 <= angle <= 60, "C2 cone, %s side: %d broken joints on a line %.1f degrees below the surface, going outward" % (name, sel.sum(), angle))
T.finish()
