#!/usr/bin/python3
"""The output opens right in ParaView (issue 15 A, docs/OUTPUT.md): a bar-spall
run (426 cells, joints damaged from the third output on) at 2 ranks with
-fdem_output_compression, read by the reader ParaView's OpenDataFile picks
(Xdmf3ReaderS for .xdmf, the one File > Open preselects):
- fields.xdmf: every output time, 426 cells and 1278 points (the exploded mesh)
  at every time, 3-component displacement and velocity, the stress as a 9-component
  tensor equal to fields.h5's (symmetric; plane strain: szz = nu (sxx + syy) to the
  strain's order), the maximum principal stress equal to the largest eigenvalue of
  the in-plane stress (numpy, not the closed form the code uses);
- WarpByVector by the displacement gives reference + displacement (x1) and
  reference + 100 displacement (x100) to round-off, from fields.h5 read with h5py;
- joints.xdmf: the same times, an empty grid before the first damage, then the
  damaged joints with explicit connectivity (each line joins its two end points),
  warped by their displacement onto joints/coordinates;
- meshio reads both files; the datasets are deflated at the level asked for and
  the run summary gives the size per output step, smaller than without compression;
  the default is deflate level 1.
- 3D (the slot-notched bar of test_bar_spall, tetrahedra): fields.xdmf's cells are
  tetrahedra (4 points each, the exploded mesh's reference XYZ), displacement and stress
  are fields.h5's, the maximum principal stress the largest eigenvalue of the full
  tensor; joints.xdmf's damaged joints are triangles (3 points each) on their reference
  points, damage = fields.h5's, point_damage at their points and broken per triangle
  as fields.h5's, warped onto joints/coordinates.
Readers and filters only (no rendering, so no X server). Exits 77 (ctest SKIP)
only when ParaView's python modules are not installed (scripts/setup.sh installs them)."""
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np

import fdemtest as T

PVPYTHON = shutil.which("pvpython")
if PVPYTHON is None and subprocess.run(["/usr/bin/python3", "-c", "import paraview.simple"], capture_output=True).returncode != 0:
    print("SKIP: ParaView is not installed (paraview, python3-paraview: scripts/setup.sh)")
    sys.exit(77)
PV = [PVPYTHON] if PVPYTHON else ["/usr/bin/python3"]

OPTS = ["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_progress_interval", "0"]
LEVEL = 4

# What ParaView sees, written to JSON by pvpython (run apart: ParaView and h5py each load an HDF5).
PV_SCRIPT = r'''
import json, sys
import numpy as np
from paraview.simple import OpenDataFile, WarpByVector
from paraview import servermanager as sm
from vtk.util.numpy_support import vtk_to_numpy

def block(src, t):
    src.UpdatePipeline(t)
    d = sm.Fetch(src)
    while d is not None and d.IsA("vtkMultiBlockDataSet"):
        d = d.GetBlock(0)
    return d

def arrays(attrs):
    return {attrs.GetArrayName(i): attrs.GetArray(i).GetNumberOfComponents() for i in range(attrs.GetNumberOfArrays())}

def grid(d, names):
    out = {"class": d.GetClassName() if d is not None else None, "points": 0, "cells": 0, "point_arrays": {}, "cell_arrays": {}}
    if d is None:
        return out
    out.update(points=d.GetNumberOfPoints(), cells=d.GetNumberOfCells(), point_arrays=arrays(d.GetPointData()), cell_arrays=arrays(d.GetCellData()))
    if d.GetNumberOfPoints():
        out["xyz"] = vtk_to_numpy(d.GetPoints().GetData()).tolist()
    if d.GetNumberOfCells():
        out["lines"] = [[d.GetCell(c).GetPointId(k) for k in range(d.GetCell(c).GetNumberOfPoints())] for c in range(d.GetNumberOfCells())]
    for where, attrs in (("point", d.GetPointData()), ("cell", d.GetCellData())):
        for n in names:
            if attrs.GetArray(n) is not None:
                out[where + ":" + n] = vtk_to_numpy(attrs.GetArray(n)).tolist()
    return out

res = {}
for name, fields in (("fields", ["displacement", "stress", "max_principal_stress"]), ("joints", ["displacement", "damage", "broken", "point_damage"])):
    r = OpenDataFile(sys.argv[1] + "/" + name + ".xdmf")
    times = list(r.TimestepValues)
    res[name] = {"reader": r.GetXMLName(), "times": times, "grids": [grid(block(r, t), fields if k in (0, len(times) - 1) else []) for k, t in enumerate(times)]}
    warped = {}
    for scale in (1.0, 100.0):
        w = WarpByVector(Input=r, Vectors=["POINTS", "displacement"], ScaleFactor=scale)
        d = block(w, times[-1])
        warped[str(scale)] = vtk_to_numpy(d.GetPoints().GetData()).tolist()
    res[name]["warped"] = warped
json.dump(res, open(sys.argv[2], "w"))
'''

plain_p, plain = T.run(OPTS + ["-fdem_output_compression", "0"])
p, out = T.run(OPTS + ["-fdem_output_compression", str(LEVEL)], ranks=2)


def paraview(out, label=""):
    """What ParaView shows of the run in out (PV_SCRIPT's JSON); stops the test if it cannot read it."""
    js = os.path.join(out, "paraview.json")
    with open(os.path.join(out, "pv.py"), "w") as f:
        f.write(PV_SCRIPT)
    pv = subprocess.run(PV + [os.path.join(out, "pv.py"), out, js], capture_output=True, text=True, timeout=300)
    if not T.check(pv.returncode == 0 and os.path.isfile(js), "%s%s reads fields.xdmf and joints.xdmf (exit %d)" % (label, os.path.basename(PV[0]), pv.returncode)):
        sys.stdout.write(pv.stdout[-3000:] + pv.stderr[-5000:])
        T.finish()
    return json.load(open(js))


res = paraview(out)

import h5py  # noqa: E402 (after ParaView ran in its own process)

with h5py.File(os.path.join(out, "fields.h5"), "r") as h5:
    steps = sorted(h5["steps"].keys())
    times = np.array([float(h5["steps"][s].attrs["time"][()]) for s in steps])
    ref = h5["mesh/reference"][()]
    nc = len(h5["mesh/cells"])
    first, last = h5["steps"][steps[0]], h5["steps"][steps[-1]]
    disp = [g["displacement"][()] for g in (first, last)]
    stress = [g["stress"][()] for g in (first, last)]
    principal = [g["max_principal_stress"][()] for g in (first, last)]
    joints = [h5["steps"][s]["joints"] if "joints" in h5["steps"][s] else None for s in steps]
    nj = [len(j["damage"]) if j is not None else 0 for j in joints]
    jlast = {k: joints[-1][k][()] for k in ("reference", "displacement", "coordinates", "damage", "cells")}
    filters = {n: (h5[n].compression, h5[n].compression_opts) for n in ("mesh/reference", "steps/%s/displacement" % steps[-1], "steps/%s/joints/damage" % steps[-1])}
with h5py.File(os.path.join(plain, "fields.h5"), "r") as h5:
    plain_filter = h5["steps"][steps[-1]]["displacement"].compression

F, J = res["fields"], res["joints"]
T.check(F["reader"] == "Xdmf3ReaderS" and J["reader"] == "Xdmf3ReaderS", "OpenDataFile picks %s for fields.xdmf and %s for joints.xdmf" % (F["reader"], J["reader"]))
T.check(len(F["times"]) == len(steps) == 9 and np.allclose(F["times"], times, rtol=1e-8, atol=0), "fields.xdmf: the %d output times of fields.h5 (%.3g .. %.3g s)" % (len(F["times"]), times[0], times[-1]))
T.check(len(J["times"]) == len(steps) and np.allclose(J["times"], times, rtol=1e-8, atol=0), "joints.xdmf: the same %d times" % len(J["times"]))
T.check(all(g["cells"] == nc == 426 and g["points"] == 3 * nc for g in F["grids"]), "fields: %d cells and %d points at every time" % (nc, 3 * nc))
want = {"displacement": 3, "velocity": 3}
wantc = {"stress": 9, "max_principal_stress": 1, "damage": 1, "fragment": 1, "region": 1}
g0, g1 = F["grids"][0], F["grids"][-1]
T.check(all(g["point_arrays"] == want and g["cell_arrays"] == wantc for g in F["grids"]), "fields: point arrays %s, cell arrays %s (name: components)" % (g1["point_arrays"], g1["cell_arrays"]))

# The data ParaView shows is fields.h5's; the geometry is the reference one at every time.
T.check(np.array_equal(np.array(g0["xyz"]), np.c_[ref, np.zeros(len(ref))]) and np.array_equal(np.array(g1["xyz"]), np.array(g0["xyz"])),
        "fields: the points are the reference coordinates (z = 0) at every time")
T.check(all(np.array_equal(np.array(g["point:displacement"]), d) for g, d in zip((g0, g1), disp)) and np.all(disp[1][:, 2] == 0) and np.abs(disp[1]).max() > 1e-6,
        "fields: displacement = fields.h5's, z = 0 (largest |u| %.3g m at the end)" % np.abs(disp[1]).max())
T.check(all(np.array_equal(np.array(g["cell:stress"]), s) for g, s in zip((g0, g1), stress)), "fields: stress tensor = fields.h5's")
S = stress[1].reshape(-1, 3, 3)
T.check(np.array_equal(S, S.transpose(0, 2, 1)) and np.all(S[:, 2, :] == 0), "stress: symmetric, no out-of-plane components (plane stress)")
eig = np.linalg.eigvalsh(S[:, :2, :2])[:, 1]
smax = np.abs(S).max()
err = np.abs(eig - np.array(g1["cell:max_principal_stress"])).max()
T.check(smax > 1e6 and err <= 1e-12 * smax, "max_principal_stress = largest in-plane eigenvalue of the stress (numpy eigvalsh): error %.2g Pa of %.3g Pa" % (err, smax))

# Plane strain: szz = lambda tr(E)/J, which for small strains is nu (sxx + syy) (Hooke's law with
# ezz = 0); they differ by the geometric nonlinearity, of the order of the strain (< 1e-3 here).
_, strain_out = T.run(OPTS + ["-fdem_plane_strain", "-ts_max_time", "3e-6", "-fdem_output_interval", "3e-6"])
with h5py.File(os.path.join(strain_out, "fields.h5"), "r") as h5:
    ds = h5["steps"][sorted(h5["steps"].keys())[-1]]["stress"]
    P, default_filter = ds[()].reshape(-1, 3, 3), (ds.compression, ds.compression_opts)
nu, pmax = 0.2, np.abs(P).max()
e = np.abs(P[:, 2, 2] - nu * (P[:, 0, 0] + P[:, 1, 1])).max()
T.check(pmax > 1e6 and e <= 2e-3 * pmax and np.all(P[:, 2, :2] == 0), "plane strain: szz = nu (sxx + syy) to %.2g of the largest stress %.3g Pa; sxz = syz = 0" % (e / pmax, pmax))

# WarpByVector: the reference is warped once by the displacement (x1 = deformed shape).
X = np.c_[ref, np.zeros(len(ref))]
tol = 4 * np.finfo(float).eps * np.abs(X).max()
for scale in (1.0, 100.0):
    e = np.abs(np.array(F["warped"][str(scale)]) - (X + scale * disp[1])).max()
    T.check(e <= tol * max(1, scale), "fields: WarpByVector x%g = reference + %g displacement (error %.2g m)" % (scale, scale, e))

# joints.xdmf: an empty grid before the first damage, then the damaged joints.
k0 = next(k for k, n in enumerate(nj) if n > 0)
T.check(k0 >= 1 and all(J["grids"][k]["cells"] == 0 and J["grids"][k]["points"] == 0 for k in range(k0)),
        "joints: empty grids at the %d times before the first damage (t = %.3g s)" % (k0, times[k0]))
T.check(all(J["grids"][k]["cells"] == nj[k] and J["grids"][k]["points"] == 2 * nj[k] for k in range(len(nj))), "joints: the damaged joints of fields.h5 at every time %s" % nj)
jg = J["grids"][-1]
jref = np.c_[jlast["reference"], np.zeros(len(jlast["reference"]))]
T.check(jg["lines"] == jlast["cells"].tolist() and np.array_equal(np.array(jg["xyz"]), jref) and jg["lines"] == [[2 * i, 2 * i + 1] for i in range(nj[-1])],
        "joints: each line joins its two reference end points (explicit connectivity)")
T.check(jg["point_arrays"].get("displacement") == 3 and np.array_equal(np.array(jg["cell:damage"]), jlast["damage"]), "joints: 3-component displacement, damage = fields.h5's")
e = np.abs(np.array(J["warped"]["1.0"])[:, :2] - jlast["coordinates"]).max()
T.check(e <= tol, "joints: WarpByVector x1 = joints/coordinates, the current mid-plane (error %.2g m)" % e)

# meshio: the fixed reference mesh with per-step data; each joints grid's explicit topology.
import meshio  # noqa: E402

with meshio.xdmf.TimeSeriesReader(os.path.join(out, "fields.xdmf")) as r:
    pts, cells = r.read_points_cells()
    t_last, pdata, cdata = r.read_data(r.num_steps - 1)
    T.check(r.num_steps == len(steps) and pts.shape == (3 * nc, 2) and cells[0].type == "triangle" and len(cells[0].data) == nc and
            abs(t_last - times[-1]) <= 1e-8 * times[-1] and np.array_equal(pdata["displacement"], disp[1]) and cdata["stress"][0].shape == (nc, 9),
            "meshio reads fields.xdmf: %d steps, %d triangles, displacement and stress" % (r.num_steps, len(cells[0].data)))
with meshio.xdmf.TimeSeriesReader(os.path.join(out, "joints.xdmf")) as r:
    counts = []
    for k in range(r.num_steps):
        r.mesh_grid = r.collection[k]  # the joints differ per step: read each grid's own topology
        pts, cells = r.read_points_cells()
        counts.append(sum(len(c.data) for c in cells if c.type == "line"))
    T.check(counts == nj, "meshio reads joints.xdmf: line cells per step %s" % counts)

# Compression and the size per output step in the summary.
T.check(all(f == ("gzip", LEVEL) for f in filters.values()) and plain_filter is None and default_filter == ("gzip", 1),
        "-fdem_output_compression %d deflates the datasets (%s); 0: none; the default is level 1" % (LEVEL, filters))
sizes = [re.search(r"Summary: fields.h5 ([0-9.]+) MB per output step \((\d+) outputs", q.stdout) for q in (plain_p, p)]
T.check(all(sizes) and [int(s.group(2)) for s in sizes] == [9, 9] and float(sizes[1].group(1)) < float(sizes[0].group(1)),
        "the run summary gives the size per output step: %s MB plain, %s MB deflated" % tuple(s.group(1) if s else "?" for s in sizes))
# 3D: tetrahedra and triangular joints (the ligament breaks by 3.2 us).
_, out3 = T.run(T.BAR_SPALL_3D + ["-fdem_progress_interval", "0", "-ts_max_time", "4e-6", "-fdem_output_interval", "2e-6"])
res3 = paraview(out3, "3D: ")
with h5py.File(os.path.join(out3, "fields.h5"), "r") as h5:
    steps3 = sorted(h5["steps"].keys())
    ref3, nc3 = h5["mesh/reference"][()], len(h5["mesh/cells"])
    g = h5["steps"][steps3[-1]]
    disp3, stress3 = g["displacement"][()], g["stress"][()]
    j3 = {k: g["joints"][k][()] for k in ("reference", "coordinates", "damage", "cells", "broken", "point_damage")}
F3, J3 = res3["fields"], res3["joints"]
T.check(F3["reader"] == "Xdmf3ReaderS" and J3["reader"] == "Xdmf3ReaderS" and len(F3["times"]) == len(steps3) == 3,
        "3D: OpenDataFile picks %s and %s, %d output times" % (F3["reader"], J3["reader"], len(F3["times"])))
g1 = F3["grids"][-1]
T.check(ref3.shape == (4 * nc3, 3) and g1["cells"] == nc3 and g1["points"] == 4 * nc3 and all(len(c) == 4 for c in g1["lines"]) and
        np.array_equal(np.array(g1["xyz"]), ref3), "3D fields: %d tetrahedra of 4 points on the reference XYZ" % nc3)
T.check(np.array_equal(np.array(g1["point:displacement"]), disp3) and np.abs(disp3[:, 2]).max() > 0 and np.array_equal(np.array(g1["cell:stress"]), stress3),
        "3D fields: displacement (3 components, z moving) and stress = fields.h5's")
S3 = stress3.reshape(-1, 3, 3)
err = np.abs(np.linalg.eigvalsh(S3)[:, 2] - np.array(g1["cell:max_principal_stress"])).max()
T.check(np.abs(S3).max() > 1e6 and err <= 1e-9 * np.abs(S3).max(), "3D: max_principal_stress = largest eigenvalue of the full stress (numpy): error %.2g Pa" % err)
jg3 = J3["grids"][-1]
T.check(jg3["cells"] == len(j3["damage"]) > 0 and all(len(c) == 3 for c in jg3["lines"]) and jg3["lines"] == j3["cells"].tolist() and
        np.array_equal(np.array(jg3["xyz"]), j3["reference"]) and np.array_equal(np.array(jg3["cell:damage"]), j3["damage"]),
        "3D joints: %d damaged joints as triangles on their reference points, damage = fields.h5's" % jg3["cells"])
pd3 = np.ravel(j3["point_damage"])
T.check(np.array_equal(np.ravel(jg3.get("point:point_damage", [])), pd3) and np.array_equal(np.ravel(jg3.get("cell:broken", [])), np.ravel(j3["broken"])) and
        np.ravel(j3["broken"]).sum() > 0,
        "3D joints: point_damage on the triangles' %d points and broken per triangle (%d broken) = fields.h5's" % (len(pd3), np.ravel(j3["broken"]).sum()))
e = np.abs(np.array(J3["warped"]["1.0"]) - j3["coordinates"]).max()
T.check(e <= 4 * np.finfo(float).eps * np.abs(j3["coordinates"]).max(), "3D joints: WarpByVector x1 = joints/coordinates (error %.2g m)" % e)
T.finish()
