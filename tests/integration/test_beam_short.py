#!/usr/bin/python3
"""Shortened, coarse versions of the paper's beam impact cases (CASES.md C1,
C2): a 200 mm x 20 mm glass beam, ends clamped, 1 mm elements at mid-span, a
steel disc (r = 25 mm) from above.

C1 (0.5 m/s, 150 us): the FEM-DEM point-A displacement history agrees with
the same mesh run as shared-node continuum FEM within 5% of its peak, and the
glass stays essentially intact: no joint breaks and the fracture energy is
below 1e-4 of the impact energy. The impact energy, 1/2 rho pi r^2 v^2
(within 0.5%: the meshed disc is a polygon inside the circle; measured
-0.29%), is conserved: kinetic + elastic + joint + contact energy plus what
was dissipated, summed here from the history's columns, stays within 1e-6
of its initial value (central differences keep a modified energy; measured
1.8e-9; the fracture bound above is 1e-4).

C2 (5.85 m/s, 80 us): cracks start at the contact zone (the first damaged
joints lie within 2 mm of the contact point, below it); inclined cracks run
down and outward from it on both sides (the cone). The test recognises the
cone by following the cracks: the broken joints linked to the contact zone
(a chain of broken joints whose end points meet within 0.2 mm, a fifth of
the element size, starting within 3 mm of the contact point) reach at least
12 mm from the axis on each side, and the outermost one lies 10-60 degrees
below the surface as seen from the contact point. (A central flexural crack
alone stays near the axis: at 40 us this measure finds the network within
1.5 mm of it, 70-90 degrees down. A least-squares line through all broken
joints near the cone, used before, was pulled flat by the horizontal
branches.)"""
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
T.check(abs(h["kinetic"][0] / KE0 - 1) < 5e-3, "C1: initial kinetic energy %.6f J, 1/2 rho pi r^2 v^2 = %.6f J (%+.2f%%)"
        % (h["kinetic"][0], KE0, 100 * (h["kinetic"][0] / KE0 - 1)))
energy = sum(h[c] for c in ["kinetic", "elastic", "joint_elastic", "contact", "fracture_dissipated", "damping_dissipated",
                            "friction_dissipated"]) - h["external_work"]
drift = abs(energy - energy[0]).max() / energy[0]
T.check(h["contact"].max() > 1e-3 * KE0 and drift < 1e-6,
        "C1: energy conserved through the impact (peak contact energy %.2e of it): largest change %.1e of the impact energy" % (h["contact"].max() / KE0, drift))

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
    seg = last["joints/coordinates"][:].reshape(-1, 2, 2)
    dmg = last["joints/damage"][:].ravel()
broken = seg[dmg >= 1]
mid = broken.mean(axis=1)
# Link broken joints whose end points meet (union-find, sweep over x).
parent = list(range(len(broken)))


def root(i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


ends = broken.reshape(-1, 2)
order = np.argsort(ends[:, 0])
for a in range(len(order)):
    for c in range(a + 1, len(order)):
        i, k = order[a], order[c]
        if ends[k, 0] - ends[i, 0] > 2e-4:
            break
        if np.hypot(*(ends[k] - ends[i])) < 2e-4:
            parent[root(i // 2)] = root(k // 2)
roots = np.array([root(i) for i in range(len(broken))])
network = np.isin(roots, roots[np.hypot(mid[:, 0], mid[:, 1]) < 3e-3])
for side, name in [(-1, "left"), (1, "right")]:
    sel = network & (np.sign(mid[:, 0]) == side)
    far = mid[sel][np.argmax(abs(mid[sel, 0]))] if sel.any() else np.zeros(2)
    angle = np.degrees(np.arctan2(-far[1], abs(far[0])))
    T.check(abs(far[0]) >= 0.012 and 10 <= angle <= 60,
            "C2 cone, %s side: the cracks from the contact zone (%d broken joints) reach %.1f mm from the axis, %.1f degrees below the surface"
            % (name, sel.sum(), 1e3 * abs(far[0]), angle))
T.finish()
