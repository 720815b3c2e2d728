#!/usr/bin/python3
"""Translation invariance (decision 19): the bar-spall model, its mesh shifted
by (d, d) for d = 0, 1, 10, 1000 m, has the same critical step (within 1e-6)
and the same history (energies, broken joints) over its whole run (8 us: the
notch ligament cracks through).

Why this can fail: element strains and joint gaps formed as differences of
absolute positions lose what is below one floating-point step of the
coordinates (1.1e-16 m at 1 m, 1.1e-13 m at 1000 m), and the power iteration
probes the stiffness with displacements of ~1e-19 m (1e-6 of the smallest
delta_p): at 1 m its K x is round-off.

What may differ: the shifted meshes are written with 17 significant digits,
so each coordinate is X + d rounded once, an error of up to eps d / 2 =
1.1e-13 m at d = 1000 against element edges of ~5e-4 m: the reference
geometry itself changes by up to ~2e-10 relative (more for the shortest
edges), and so may the energies. Contact still works from absolute positions,
whose round-off (same 1.1e-13 m) is far below its overlaps. So the energies
may move by about eps d / h of themselves (h = 0.5 mm, the element size):
they are compared within 1e-12 (the round-off of the unshifted sums, d = 0)
+ 10 eps d / h of the largest energy (10: the shortest edges, and the
strain energy being the sum of many such terms), i.e. 5e-12 at 1 m and
4.4e-9 at 1000 m; measured 1.5e-13, 1.8e-12, 4.6e-11 at 1, 10, 1000 m. The
old code gets the critical step 2.3 times too large at 1 m, 2700 times at
10 m, and every shifted run blows up; its discs 1000 m out differ by 5e-3
in energy and 1e-2 in velocity (their element strains from positions).

Contact keeps absolute positions (decision 19): two steel discs
(tests/integration/two_discs.opts, the left one moved 8 mm closer and
thrown at 20 m/s so that they collide within 0.25 ms) shifted by 1000 m
collide the same way. The overlaps see the coordinates' round-off,
eps d = 2.2e-13 m, against penetrations of ~6e-7 m (the peak contact
energy 6.8 J ~ 3 Ep t w delta^2 / h over a contact width w ~ 3 mm, h = 1 mm,
Ep = 2e12 Pa): 4e-7 of each overlap; energies are compared within 1e-6 of
the largest energy and probe velocities within 1e-6 of the impact speed
(measured: 9e-9 and 1.3e-8)."""
import os
import numpy as np
import fdemtest as T

OPTS = "examples/bar-spall/bar-spall.opts"
work = T.temporary_dir()
base = os.path.join(work, "bar-spall.msh")
# The mesh once, with gmsh, in the MSH 2.2 ASCII format (lc = 0.5 mm: 426 triangles).
import subprocess
subprocess.run(["gmsh", os.path.join(T.ROOT, "examples/bar-spall/bar-spall.geo"), "-2", "-format", "msh22",
                "-o", base], check=True, capture_output=True)
lines = open(base).read().split("\n")


def shifted(d, lines=lines, name="bar-spall", move=lambda x: x):
    """The mesh with every node at move(x) + (d, d), each coordinate rounded once."""
    first = lines.index("$Nodes") + 2
    out = list(lines)
    for i in range(first, first + int(lines[first - 1])):
        tag, x, y, z = out[i].split()
        out[i] = "%s %r %r %s" % (tag, move(float(x)) + d, float(y) + d, z)
    path = os.path.join(work, "%s-%g.msh" % (name, d))
    open(path, "w").write("\n".join(out))
    return path


def critical_step(stdout):
    for line in stdout.splitlines():
        if "critical time step" in line:
            return float(line.split("critical time step")[1].split()[0])
    raise SystemExit("FAIL: no critical time step in the output")


runs = {}
for d in [0, 1, 10, 1000]:
    # v = v0 + G X with G = 100 1/s: the same velocity field on the shifted mesh needs v0 - G d.
    p, out = T.run(["-options_file", OPTS, "-fdem_mesh", shifted(d),
                    "-fdem_bar_initial_velocity", "%r,0" % (-1.0 - 100.0 * d),
                    "-fdem_output_interval", "0", "-fdem_progress_interval", "0",
                    "-fdem_write_fields", "0"], expect_ok=False)
    h = T.csv(out + "/history.csv") if os.path.exists(out + "/history.csv") else None
    runs[d] = (p.returncode, critical_step(p.stdout), h)

code0, dt0, h0 = runs[0]
T.check(code0 == 0 and h0 is not None and h0["broken_joints"][-1] > 0,
        "unshifted run completes and cracks (%d broken joints)" % (h0["broken_joints"][-1] if h0 is not None else -1))
scale = max(h0["kinetic"].max(), h0["elastic"].max())
names = ["kinetic", "elastic", "joint_elastic", "fracture_dissipated", "total_energy"]
for d in [1, 10, 1000]:
    code, dt, h = runs[d]
    T.check(abs(dt / dt0 - 1) < 1e-6, "shift %g m: critical step %.6e s against %.6e s unshifted" % (d, dt, dt0))
    ok = code == 0 and h is not None and len(h) == len(h0)
    T.check(ok, "shift %g m: the run completes with the unshifted run's %d history rows" % (d, len(h0)))
    if not ok:
        continue
    err = max(np.abs(h[n] - h0[n]).max() for n in names) / scale
    tol = 1e-12 + 10 * np.finfo(float).eps * d / 0.5e-3
    T.check(err < tol, "shift %g m: energies agree to %.2e of the largest energy (%.1e)" % (d, err, tol))
    T.check(np.array_equal(h["broken_joints"], h0["broken_joints"]),
            "shift %g m: broken joints %d at the end, the same at every history row" % (d, h["broken_joints"][-1]))

# Contact from absolute positions, 1000 m out.
discs = os.path.join(work, "two-discs.msh")
subprocess.run(["gmsh", os.path.join(T.ROOT, "tests/integration/meshes/two-discs.geo"), "-2", "-format", "msh22",
                "-o", discs], check=True, capture_output=True)
disc_lines = open(discs).read().split("\n")
hist, probes = {}, {}
for d in [0, 1000]:
    mesh = shifted(d, disc_lines, "two-discs", lambda x: x + 8e-3 if x < 0 else x) # left disc 8 mm closer: 2 mm gap
    _, out = T.run(["-options_file", "tests/integration/two_discs.opts", "-fdem_mesh", mesh,
                    "-fdem_disc_left_initial_velocity", "20,0", "-ts_max_time", "0.25e-3", "-fdem_history_interval", "20",
                    "-fdem_probe_L", "%r,%r" % (-0.007 + d, 0.0 + d), "-fdem_probe_R", "%r,%r" % (0.015 + d, 0.0 + d),
                    "-fdem_progress_interval", "0"])
    hist[d], probes[d] = T.csv(out + "/history.csv"), T.csv(out + "/probes.csv")
a, b = hist[0], hist[1000]
T.check(a["contact"].max() > 0 and probes[0]["R_vx"][-1] > 10, # equal masses: the right disc takes the speed
        "discs collide: peak contact energy %.3g J of %.3g J kinetic, right disc at %.2f m/s after"
        % (a["contact"].max(), a["kinetic"][0], probes[0]["R_vx"][-1]))
ok = len(a) == len(b)
T.check(ok, "discs shifted 1000 m: the same %d history rows" % len(a))
if ok:
    scale = max(a["kinetic"].max(), a["elastic"].max())
    err = max(np.abs(a[n] - b[n]).max() for n in ["kinetic", "elastic", "contact", "total_energy"]) / scale
    T.check(err < 1e-6, "discs shifted 1000 m: energies agree to %.2e of the largest energy (1e-6)" % err)
    verr = max(np.abs(probes[0][n] - probes[1000][n]).max() for n in ["L_vx", "L_vy", "R_vx", "R_vy"]) / 20.0
    T.check(verr < 1e-6, "discs shifted 1000 m: probe velocities agree to %.2e of the impact speed (1e-6)" % verr)
T.finish()
