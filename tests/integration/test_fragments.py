#!/usr/bin/python3
"""Fragments (METHOD.md Sec. 8, docs/OUTPUT.md fragments_NNNNNNNN.csv):
bar-spall breaks along the ligament x = 10 mm into its two halves. Step 0 has
one fragment; the last output two, each exactly the cells of one half, with
its mass (rho x area, summing to the bar's mass), and the halves move apart
(opposite vx). After the fracture each half rings (its mean velocity swings
between about 0.2 and 2.2 m/s, period ~7.6 us), so the end velocities +-1 m/s
are checked on the mean since the fracture over a longer run (40 us): centroid
displacement / time. At 2 ranks the last CSV equals the serial one, and the
per-cell `fragment` dataset of fields.h5 names the two halves. Shared-node
regions (two free fem discs, serial) give one fragment per disc."""
import glob
import os

import h5py
import numpy as np

import fdemtest as T

RHO = 2500.0
M_BAR = RHO * (0.02 * 0.002 - 0.5 * 0.2e-3 * 0.4e-3) * 1.0  # notched bar, thickness 1 m
BAR = ["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_progress_interval", "0"]


def fragment_files(out):
    return sorted(glob.glob(os.path.join(out, "fragments_*.csv")))


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True, ndmin=1)


def step_of(path):
    return int(os.path.basename(path)[len("fragments_"):-len(".csv")])


def mesh_cells(out):
    """Reference key and area of each output cell, and the h5 file's step groups."""
    with h5py.File(os.path.join(out, "fields.h5"), "r") as f:
        key = f["mesh/cell_key"][:].reshape(-1, 2)
        X = f["mesh/reference"][:].reshape(-1, 3, 2)
        a, b = X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]
        area = 0.5 * abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        times = {int(s): float(np.ravel(f["steps"][s].attrs["time"])[0]) for s in f["steps"]}
        last = sorted(f["steps"].keys())[-1]
        frag = f["steps"][last]["fragment"][:].ravel()
    return key, area, times, frag


def halves(out, tag):
    """Checks of the last output of a bar-spall run; returns its fragments."""
    files = fragment_files(out)
    key, area, _, frag = mesh_cells(out)
    first, last = read(files[0]), read(files[-1])
    T.check(step_of(files[0]) == 0 and len(first) == 1 and first["cells"][0] == len(key),
            "%s: step 0 is one fragment of all %d cells (%d fragment(s))" % (tag, len(key), len(first)))
    T.check(len(last) == 2, "%s: last output (step %d) has 2 fragments (%d)" % (tag, step_of(files[-1]), len(last)))
    if len(last) != 2:
        return last
    total = last["mass"].sum()
    T.check(abs(total / M_BAR - 1) < 1e-9, "%s: masses sum to the bar's %.12e kg (%.12e)" % (tag, M_BAR, total))
    T.check(np.all(abs(last["mass"] / (0.5 * M_BAR) - 1) < 0.05),
            "%s: each fragment about half the mass (%s of M/2)" % (tag, np.round(last["mass"] / (0.5 * M_BAR), 4)))
    left = key[:, 0] < 0.01
    L = int(np.argmin(last["cx"]))  # the fragment on the left
    R = 1 - L
    for side, sel, i in [("left", left, L), ("right", ~left, R)]:
        m = RHO * area[sel].sum()
        T.check(last["cells"][i] == sel.sum() and abs(last["mass"][i] / m - 1) < 1e-9,
                "%s: %s fragment = the %s half: %d cells (%d), %.12e kg (%.12e)" % (tag, "left" if i == L else "right", side,
                                                                                   last["cells"][i], sel.sum(), last["mass"][i], m))
        T.check(np.all(frag[sel] == last["fragment"][i]),
                "%s: fields.h5 fragment = %d on every cell of the %s half" % (tag, last["fragment"][i], side))
    T.check(sorted(set(frag.tolist())) == [0.0, 1.0], "%s: fields.h5 fragment has 2 distinct values (%s)" % (tag, sorted(set(frag.tolist()))))
    vx = last["vx"]
    T.check(vx[L] < 0 < vx[R] and abs(vx[L] + vx[R]) < 1e-3,
            "%s: the halves move apart, vx left %.6e, right %.6e m/s (opposite)" % (tag, vx[L], vx[R]))
    return last


# Serial: step 0, the two halves.
_, serial = T.run(BAR)
last = halves(serial, "bar-spall serial")
with open(os.path.join(serial, "fields.xdmf")) as f:
    T.check('Attribute Name="fragment"' in f.read(), "fields.xdmf lists the fragment attribute")

# Mean velocity of each half since the fracture, over about 4.5 ringing periods.
_, long_run = T.run(BAR + ["-ts_max_time", "40e-6", "-fdem_output_interval", "5e-7"])
files = fragment_files(long_run)
_, _, times, _ = mesh_cells(long_run)
two = [(times[step_of(p)], read(p)) for p in files if len(read(p)) == 2]
T.check(len(read(files[-1])) == 2 and len(two) > 10, "bar-spall 40 us: still 2 fragments at the end (%d outputs with 2)" % len(two))
if len(two) > 1:
    (t0, a0), (t1, a1) = two[0], two[-1]
    v = (np.sort(a1["cx"]) - np.sort(a0["cx"])) / (t1 - t0)  # left half first at both times
    T.check(abs(v[0] + 1) < 0.1 and abs(v[1] - 1) < 0.1,
            "bar-spall 40 us: mean vx since the fracture (%.2f..%.2f us) left %.4f, right %.4f m/s (-1, +1 within 10%%)"
            % (t0 * 1e6, t1 * 1e6, v[0], v[1]))

# 2 ranks: the same fragments, summed in the same (key) order.
_, par = T.run(BAR, ranks=2)
plast = halves(par, "bar-spall 2 ranks")
T.check(len(fragment_files(par)) == len(fragment_files(serial)), "2 ranks: as many fragment files as serial (%d)" % len(fragment_files(par)))
same = plast.shape == last.shape and np.array_equal(plast["fragment"], last["fragment"]) and np.array_equal(plast["cells"], last["cells"])
T.check(same, "2 ranks: last CSV has the serial fragments and cell counts")
if same:
    dm = np.max(abs(plast["mass"] / last["mass"] - 1))
    T.check(dm <= 1e-12, "2 ranks: masses equal serial to %.1e relative (<= 1e-12)" % dm)
    worst = max(np.max(abs(plast[c] - last[c])) / max(np.max(abs(last[c])), 1e-300) for c in ["vx", "vy", "cx", "cy"])
    T.check(worst <= 1e-10, "2 ranks: vx, vy, cx, cy equal serial to %.1e of each column's largest value" % worst)
skey, _, _, sfrag = mesh_cells(serial)
pkey, _, _, pfrag = mesh_cells(par)
so, po = np.lexsort(skey.T[::-1]), np.lexsort(pkey.T[::-1])
T.check(np.array_equal(skey[so], pkey[po]) and np.array_equal(sfrag[so], pfrag[po]),
        "2 ranks: fields.h5 fragment of every cell (matched by cell_key) equals serial")

# Shared-node regions: two free fem discs (no joints) are one fragment each, not one per cell.
DISC = ["-fdem_mesh", "tests/integration/meshes/two-discs.geo", "-ts_max_steps", "20", "-fdem_progress_interval", "0"]
for side, v0 in [("left", "5,0"), ("right", "0,0")]:
    DISC += ["-fdem_disc_%s_density" % side, "7800", "-fdem_disc_%s_youngs_modulus" % side, "200e9",
             "-fdem_disc_%s_poisson_ratio" % side, "0.3", "-fdem_disc_%s_discretisation" % side, "fem",
             "-fdem_disc_%s_initial_velocity" % side, v0]
_, discs = T.run(DISC)
key, area, _, frag = mesh_cells(discs)
d = read(fragment_files(discs)[-1])
ok = len(d) == 2
T.check(ok, "fem discs: 2 fragments (%d)" % len(d))
if ok:
    L = int(np.argmin(d["cx"]))
    for i, sel, vx in [(L, key[:, 0] < 0, 5.0), (1 - L, key[:, 0] > 0, 0.0)]:
        m = 7800 * area[sel].sum()
        T.check(d["cells"][i] == sel.sum() and abs(d["mass"][i] / m - 1) < 1e-9 and abs(d["vx"][i] - vx) < 1e-9 and np.all(frag[sel] == d["fragment"][i]),
                "fem discs: fragment %d = the disc at x %s 0: %d cells (%d), %.9e kg (%.9e), vx %.9f (%g)"
                % (d["fragment"][i], "<" if vx else ">", d["cells"][i], sel.sum(), d["mass"][i], m, d["vx"][i], vx))
T.finish()
