#!/usr/bin/python3
"""Shared readers for the FEM-DEM solver's output directory (docs/OUTPUT.md).

Readers
    read_history(outdir)        history.csv  -> Table (column name -> numpy array)
    read_probes(outdir)         probes.csv   -> Table; probe_names(table)
    FieldsFile(outdir)          fields.h5: .steps (sorted by step number, with time),
                                .mesh(), .read_step(step), .find_step(...), .nearest_step(t);
                                .dim (2 or 3), .mesh_3d(), .read_step_3d(step) for
                                tetrahedra and triangular joints
    fragment_files(outdir)      {step number: path} of fragments_NNNNNNNN.csv
    read_fragments(path)        one fragments CSV -> Table

Derived quantities (used by render_cracks.py)
    mesh_topology(mesh)         interior edges shared by two cells of the exploded mesh
    match_joints(...)           damaged joints -> interior edges (nearest mid-plane)
    fragment_labels(...)        connected groups of cells still joined (union over
                                interior edges whose joint is not broken)

Errors that concern the user's input (missing directory, file, column, step) raise
FdemIOError; the command-line tools turn it into a message and exit code 2.
Only numpy and h5py (Debian packages) are needed; run with /usr/bin/python3.
"""

import csv
import glob
import os
import re
import sys
from collections import OrderedDict, namedtuple

import numpy as np

# A joint's damage (its largest point's) reaches 1 when one of its points is broken.
# The tolerance absorbs a solver that writes 1 - eps.
BROKEN_DAMAGE = 1.0 - 1e-9


def _joint_state(jg, jd, npts, name):
    """(broken (Nj) bool, point damage (Nj, npts) or None) of a joints group: broken is
    decision 28's rule (every point broken) from joints/broken, or, in files written
    before it was there, damage >= BROKEN_DAMAGE (some point broken)."""
    if "broken" in jg:
        broken = _as_shape(jg["broken"][()], (), name + "/broken") > 0.5
        if len(broken) != len(jd):
            raise FdemIOError("%s/broken: %d values for %d joints" % (name, len(broken), len(jd)))
    else:
        broken = jd >= BROKEN_DAMAGE
    point = None
    if "point_damage" in jg:
        point = np.asarray(jg["point_damage"][()], dtype=float).reshape(-1)
        if len(point) != npts * len(jd):
            raise FdemIOError("%s/point_damage: %d values for %d joints of %d points"
                              % (name, len(point), len(jd), npts))
        point = point.reshape(-1, npts)
    return broken, point

HISTORY_COLUMNS = ["step", "time", "kinetic", "elastic", "joint_elastic",
                   "fracture_dissipated", "damping_dissipated", "external_work",
                   "total_energy", "broken_joints", "damaged_joints"]
ENERGY_COLUMNS = ["kinetic", "elastic", "joint_elastic", "fracture_dissipated",
                  "damping_dissipated", "external_work", "contact"]
PROBE_QUANTITIES = ["ux", "uy", "uz", "vx", "vy", "vz"]  # uz, vz: 3D runs
FRAGMENT_COLUMNS = ["fragment", "cells", "mass", "vx", "vy", "cx", "cy"]


class FdemIOError(Exception):
    """A missing or malformed output file, column or step (user-facing message)."""


def fail(message, code=2):
    """Print 'error: message' to stderr and exit (used by the command-line tools)."""
    prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "fdem"
    print("%s: error: %s" % (prog, message), file=sys.stderr)
    sys.exit(code)


def run_main(main):
    """Call main(); turn FdemIOError into 'error: ...' and exit code 2."""
    try:
        rc = main()
    except FdemIOError as exc:
        fail(str(exc))
    sys.exit(rc or 0)


def check_dir(outdir):
    if not os.path.exists(outdir):
        raise FdemIOError("output directory '%s' does not exist" % outdir)
    if not os.path.isdir(outdir):
        raise FdemIOError("'%s' is not a directory" % outdir)
    return outdir


def output_file(outdir, name):
    """Path of a file in the output directory; FdemIOError if missing."""
    check_dir(outdir)
    path = os.path.join(outdir, name)
    if not os.path.isfile(path):
        raise FdemIOError("file '%s' not found" % path)
    return path


# --------------------------------------------------------------------------
# CSV files
# --------------------------------------------------------------------------
class Table(OrderedDict):
    """Column name -> 1-D float array, in file order. .path, .columns, .nrows."""

    path = None

    @property
    def columns(self):
        return list(self.keys())

    @property
    def nrows(self):
        return len(next(iter(self.values()))) if self else 0

    def require(self, *names):
        missing = [n for n in names if n not in self]
        if missing:
            raise FdemIOError("'%s' has no column(s) %s (columns: %s)"
                              % (self.path, ", ".join(missing), ", ".join(self.columns)))


def read_csv(path):
    """Read a comma-separated file with one header row into a Table.

    Rows with the wrong number of fields or non-numeric values are skipped with a
    warning on stderr (a run still in progress may leave a half-written last line).
    """
    if not os.path.isfile(path):
        raise FdemIOError("file '%s' not found" % path)
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise FdemIOError("file '%s' is empty (no header row)" % path)
        rows, bad = [], 0
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not f.strip() for f in row):
                continue
            if len(row) != len(header):
                bad += 1
                continue
            try:
                rows.append([float(f) for f in row])
            except ValueError:
                bad += 1
    if bad:
        print("warning: skipped %d malformed row(s) in '%s'" % (bad, path), file=sys.stderr)
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    table = Table()
    for i, name in enumerate(header):
        if name in table:
            raise FdemIOError("file '%s' has duplicate column '%s'" % (path, name))
        table[name] = data[:, i]
    table.path = path
    return table


def read_history(outdir):
    """history.csv as a Table (requires at least 'time')."""
    table = read_csv(output_file(outdir, "history.csv"))
    table.require("time")
    return table


def read_probes(outdir):
    """probes.csv as a Table (columns time, NAME_ux, NAME_uy, NAME_vx, NAME_vy ...)."""
    table = read_csv(output_file(outdir, "probes.csv"))
    table.require("time")
    return table


def probe_names(table):
    """Probe names in column order (a probe is listed when any NAME_q column exists)."""
    names = []
    for col in table.columns:
        if "_" in col:
            name, q = col.rsplit("_", 1)
            if q in PROBE_QUANTITIES and name not in names:
                names.append(name)
    return names


def fragment_files(outdir):
    """{step number: path} of fragments_NNNNNNNN.csv files (empty if there are none)."""
    check_dir(outdir)
    files = {}
    for path in glob.glob(os.path.join(outdir, "fragments_*.csv")):
        m = re.match(r"fragments_(\d+)\.csv$", os.path.basename(path))
        if m:
            files[int(m.group(1))] = path
    return dict(sorted(files.items()))


def read_fragments(path):
    """One fragments CSV (fragment,cells,mass,vx,vy,cx,cy) as a Table."""
    table = read_csv(path)
    table.require("fragment", "cells")
    return table


# --------------------------------------------------------------------------
# fields.h5
# --------------------------------------------------------------------------
StepInfo = namedtuple("StepInfo", "index name step time")


def _scalar_attr(obj, key):
    if key not in obj.attrs:
        return None
    value = np.ravel(np.asarray(obj.attrs[key]))
    if value.size == 0:
        return None
    v = value[0]
    if isinstance(v, (bytes, np.bytes_)):
        v = v.decode()
    return float(v)


def _as_shape(data, tail, what):
    """Reshape a dataset to (-1, *tail) (or 1-D): PETSc may add a leading time or a
    trailing block dimension of size 1, or write a block vector flat."""
    data = np.asarray(data)
    width = int(np.prod(tail)) if tail else 1
    if data.size % width:
        raise FdemIOError("dataset %s has shape %s, expected (N, %s)"
                          % (what, data.shape, ", ".join(map(str, tail))))
    return data.reshape((-1,) + tuple(tail)) if tail else data.reshape(-1)


def _vector(data, what):
    """A vector dataset as (N, 2): the solver writes 3 components (z = 0 in 2D)."""
    data = np.asarray(data)
    if data.ndim == 2 and data.shape[1] == 3:
        return data[:, :2]
    return _as_shape(data, (2,), what)


def _step_dataset(data, key, tail, what):
    """A step dataset in the shape STEP_FIELDS gives: vectors (N, 2); the stress as
    (N, 3) sxx, syy, sxy from the 3x3 row-major tensor (N, 9) (or an older (N, 3))."""
    data = np.asarray(data)
    if key == "stress" and data.ndim == 2 and data.shape[1] == 9:
        return data[:, [0, 4, 1]]
    if tail == (2,):
        return _vector(data, what)
    return _as_shape(data, tail, what)


class FieldsFile:
    """fields.h5 of an output directory. Use as a context manager or call close().

    .steps      list of StepInfo(index, name, step, time), sorted by step number
    .mesh()     dict cells (Nc,3) int, reference (3Nc,2), region (Nc) int,
                cell_key (Nc,2) (None if absent)
    .read_step(s, fields=None)
                dict with the step's datasets: coordinates, displacement, velocity
                (3Nc,2), stress (Nc,3: sxx, syy, sxy), damage (Nc), joint_coordinates
                (Nj,2,2), joint_damage (Nj), joint_broken (Nj, bool), joint_point_damage
                (Nj,2; None in older files) (empty arrays if the step has no joints
                group), joint_reference (Nj,2,2; None in files before issue 15),
                plus 'info' (StepInfo) and any other per-cell dataset such as
                'fragment' or 'max_principal_stress'. s: a StepInfo, a step number, or a
                group name. The solver writes 3-component vectors (z = 0), the stress as
                a 3x3 tensor and no per-step coordinates (docs/OUTPUT.md): these are
                returned in the 2D shapes above, coordinates = reference + displacement.
                Older files (2-component vectors, stress (Nc,3), coordinates) read the same.
    """

    STEP_FIELDS = {"coordinates": (2,), "displacement": (2,), "velocity": (2,),
                   "stress": (3,), "damage": ()}

    def __init__(self, outdir_or_file):
        import h5py  # imported here so CSV-only tools work without h5py
        path = outdir_or_file
        if os.path.isdir(path):
            path = os.path.join(path, "fields.h5")
        elif not os.path.exists(path) and not path.endswith(".h5"):
            check_dir(path)
        if not os.path.isfile(path):
            raise FdemIOError("file '%s' not found" % path)
        self.path = path
        try:
            self.h5 = h5py.File(path, "r")
        except OSError as exc:
            raise FdemIOError("cannot open '%s' as HDF5: %s" % (path, exc))
        if "mesh" not in self.h5:
            raise FdemIOError("'%s' has no /mesh group" % path)
        self._mesh = None
        self.steps = self._list_steps()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if getattr(self, "h5", None) is not None:
            self.h5.close()
            self.h5 = None

    def _list_steps(self):
        if "steps" not in self.h5:
            return []
        items = []
        for name, grp in self.h5["steps"].items():
            step = _scalar_attr(grp, "step")
            if step is None:
                try:
                    step = int(name)
                except ValueError:
                    continue
            time = _scalar_attr(grp, "time")
            if time is None:
                print("warning: step group '%s' in '%s' has no time attribute"
                      % (name, self.path), file=sys.stderr)
                time = float("nan")
            items.append((int(round(step)), name, time))
        items.sort()
        return [StepInfo(i, name, step, time) for i, (step, name, time) in enumerate(items)]

    def _require_steps(self):
        if not self.steps:
            raise FdemIOError("'%s' contains no output steps (/steps is empty)" % self.path)

    def mesh(self):
        if self._mesh is None:
            g = self.h5["mesh"]
            for key in ("cells", "reference"):
                if key not in g:
                    raise FdemIOError("'%s' has no /mesh/%s" % (self.path, key))
            cells = _as_shape(g["cells"][()], (3,), "/mesh/cells")
            cells = np.rint(cells).astype(np.int64) if cells.dtype.kind == "f" else cells.astype(np.int64)
            reference = _as_shape(g["reference"][()], (2,), "/mesh/reference")
            nc = len(cells)
            region = (np.rint(_as_shape(g["region"][()], (), "/mesh/region")).astype(int)
                      if "region" in g else np.zeros(nc, dtype=int))
            cell_key = _as_shape(g["cell_key"][()], (2,), "/mesh/cell_key") if "cell_key" in g else None
            if cells.size and cells.max() >= len(reference):
                raise FdemIOError("/mesh/cells in '%s' refers to node %d but /mesh/reference "
                                  "has %d nodes" % (self.path, cells.max(), len(reference)))
            if len(region) != nc:
                raise FdemIOError("/mesh/region in '%s' has %d entries for %d cells"
                                  % (self.path, len(region), nc))
            self._mesh = {"cells": cells, "reference": reference, "region": region,
                          "cell_key": cell_key}
        return self._mesh

    @property
    def dim(self):
        """3 for a tetrahedral mesh (/mesh/cells (Nc, 4), OUTPUT.md "3D meshes"), else 2."""
        g = self.h5["mesh"]
        ref, cells = g["reference"], g["cells"]
        if len(ref.shape) == 2 and ref.shape[1] == 3 and len(cells.shape) == 2 and cells.shape[1] == 4:
            return 3
        return 2

    def mesh_3d(self):
        """A tetrahedral mesh: dict cells (Nc,4) int, reference (4Nc,3), region (Nc) int."""
        if self.dim != 3:
            raise FdemIOError("'%s' holds a 2D mesh (/mesh/cells is not (N, 4))" % self.path)
        g = self.h5["mesh"]
        cells = np.rint(_as_shape(g["cells"][()], (4,), "/mesh/cells")).astype(np.int64)
        reference = _as_shape(g["reference"][()], (3,), "/mesh/reference")
        region = (np.rint(_as_shape(g["region"][()], (), "/mesh/region")).astype(int)
                  if "region" in g else np.zeros(len(cells), dtype=int))
        if cells.size and cells.max() >= len(reference):
            raise FdemIOError("/mesh/cells in '%s' refers to node %d but /mesh/reference "
                              "has %d nodes" % (self.path, cells.max(), len(reference)))
        return {"cells": cells, "reference": reference, "region": region}

    def read_step_3d(self, step):
        """A step of a tetrahedral mesh: dict info, coordinates (4Nc,3) = reference +
        displacement, joint_coordinates and joint_reference (Nj,3,3) (each damaged
        joint's triangle), joint_damage (Nj), joint_broken (Nj, bool) and
        joint_point_damage (Nj,3; None in older files) (OUTPUT.md "3D meshes")."""
        info = self.find_step(step)
        g = self.h5["steps"][info.name]
        ref = self.mesh_3d()["reference"]
        if "displacement" not in g:
            raise FdemIOError("step %d in '%s' has no displacement" % (info.step, self.path))
        disp = _as_shape(g["displacement"][()], (3,), g.name + "/displacement")
        if len(disp) != len(ref):
            raise FdemIOError("%s/displacement in '%s' has %d nodes, the mesh has %d"
                              % (g.name, self.path, len(disp), len(ref)))
        out = {"info": info, "coordinates": ref + disp}
        jg = g["joints"] if "joints" in g else {}
        if "damage" in jg and "reference" in jg:
            jref = _as_shape(jg["reference"][()], (3, 3), g.name + "/joints/reference")
            jd = _as_shape(jg["damage"][()], (), g.name + "/joints/damage")
            if "coordinates" in jg:
                jc = _as_shape(jg["coordinates"][()], (3, 3), g.name + "/joints/coordinates")
            else:
                jc = jref + _as_shape(jg["displacement"][()], (3, 3), g.name + "/joints/displacement")
            if not len(jc) == len(jref) == len(jd):
                raise FdemIOError("%s/joints in '%s': %d triangles but %d damage values"
                                  % (g.name, self.path, len(jc), len(jd)))
        else:
            jref, jc, jd = np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), np.zeros(0)
        out["joint_coordinates"], out["joint_reference"], out["joint_damage"] = jc, jref, jd
        out["joint_broken"], out["joint_point_damage"] = _joint_state(jg, jd, 3, g.name + "/joints")
        return out

    def available(self):
        return ", ".join("%d (t=%.6g s)" % (s.step, s.time) for s in self.steps) or "none"

    def find_step(self, step):
        """StepInfo for a step number (or a StepInfo / group name)."""
        self._require_steps()
        if isinstance(step, StepInfo):
            return step
        if isinstance(step, str) and not step.lstrip("-").isdigit():
            for s in self.steps:
                if s.name == step:
                    return s
            raise FdemIOError("no step group '%s' in '%s'" % (step, self.path))
        n = int(step)
        for s in self.steps:
            if s.step == n:
                return s
        raise FdemIOError("no output step %d in '%s' (available steps: %s)"
                          % (n, self.path, self.available()))

    def nearest_step(self, time):
        """StepInfo of the output step whose time is nearest to 'time' (s)."""
        self._require_steps()
        times = np.array([s.time for s in self.steps])
        return self.steps[int(np.nanargmin(np.abs(times - time)))]

    def last_step(self):
        self._require_steps()
        return self.steps[-1]

    def read_step(self, step, fields=None):
        info = self.find_step(step)
        g = self.h5["steps"][info.name]
        nc = len(self.mesh()["cells"])
        out = {"info": info}
        wanted = fields if fields is not None else list(self.STEP_FIELDS) + ["joints"]
        for key, tail in self.STEP_FIELDS.items():
            if key in wanted:
                if key in g:
                    out[key] = _step_dataset(g[key][()], key, tail, "%s/%s" % (g.name, key))
                else:
                    out[key] = None
        if "coordinates" in wanted and out.get("coordinates") is None:
            disp = out.get("displacement")
            if disp is None and "displacement" in g:
                disp = _step_dataset(g["displacement"][()], "displacement", (2,), g.name + "/displacement")
            if disp is not None and len(disp) == len(self.mesh()["reference"]):
                out["coordinates"] = self.mesh()["reference"] + disp
        # any other per-cell dataset (e.g. a 'fragment' id field)
        for key, ds in g.items():
            if key not in out and key != "joints" and hasattr(ds, "shape") and \
                    (fields is None or key in fields):
                arr = np.asarray(ds[()])
                out[key] = arr.reshape(-1) if arr.size == nc else arr
        if "joints" in wanted:
            jg = g["joints"] if "joints" in g else {}
            if "damage" in jg and ("coordinates" in jg or ("reference" in jg and "displacement" in jg)):
                if "coordinates" in jg:
                    jc = _as_shape(jg["coordinates"][()], (2, 2), g.name + "/joints/coordinates")
                else:
                    jc = (_as_shape(jg["reference"][()], (2,), g.name + "/joints/reference") +
                          _vector(jg["displacement"][()], g.name + "/joints/displacement")).reshape(-1, 2, 2)
                jd = _as_shape(g["joints"]["damage"][()], (), g.name + "/joints/damage")
                if len(jc) != len(jd):
                    raise FdemIOError("%s/joints in '%s': %d joint end-point pairs but %d damage "
                                      "values" % (g.name, self.path, len(jc), len(jd)))
            else:
                jc, jd = np.zeros((0, 2, 2)), np.zeros(0)
            out["joint_coordinates"], out["joint_damage"] = jc, jd
            out["joint_broken"], out["joint_point_damage"] = _joint_state(jg, jd, 2, g.name + "/joints")
            # reference end points (files since issue 15; None in older ones)
            out["joint_reference"] = (_as_shape(jg["reference"][()], (2, 2), g.name + "/joints/reference")
                                      if "reference" in jg else (jc.copy() if not len(jd) else None))
        for key in ("coordinates", "displacement", "velocity"):
            if out.get(key) is not None and len(out[key]) != 3 * nc:
                raise FdemIOError("%s/%s in '%s' has %d nodes, the mesh has %d"
                                  % (g.name, key, self.path, len(out[key]), 3 * nc))
        return out


# --------------------------------------------------------------------------
# Topology of the exploded mesh, joints, fragments
# --------------------------------------------------------------------------
def mesh_topology(mesh):
    """Interior edges of the exploded mesh: pairs of cells whose edges have the same
    reference end points (an original mesh edge, i.e. a potential joint).

    Returns dict with
      edges  (Ne, 2)    the two cells of each interior edge
      nodes  (Ne, 2, 2) output node indices: nodes[e, side, end] (side = cell 0/1,
                        end = the edge's two reference vertices, same order both sides)
      length (Ne)       reference edge length
    """
    cells, ref = mesh["cells"], mesh["reference"]
    nc = len(cells)
    if nc == 0:
        return {"edges": np.zeros((0, 2), int), "nodes": np.zeros((0, 2, 2), int),
                "length": np.zeros(0)}
    span = float(np.ptp(ref, axis=0).max()) or 1.0
    q = np.rint(ref / (1e-9 * span)).astype(np.int64)
    _, vid = np.unique(q, axis=0, return_inverse=True)
    vid = vid.reshape(-1)
    loc = np.array([[0, 1], [1, 2], [2, 0]])
    en = cells[:, loc].reshape(-1, 2)                 # (3Nc, 2) output nodes of each cell edge
    ev = vid[en]
    swap = ev[:, 0] > ev[:, 1]
    en[swap] = en[swap][:, ::-1]
    ev = np.sort(ev, axis=1)
    ecell = np.repeat(np.arange(nc), 3)
    order = np.lexsort((ecell, ev[:, 1], ev[:, 0]))
    evs = ev[order]
    same = np.all(evs[1:] == evs[:-1], axis=1)
    first = np.nonzero(same)[0]
    # keep only pairs (an edge on 3+ cells would mean overlapping regions: skip extras)
    if len(first):
        triple = np.zeros(len(first), bool)
        triple[1:] = first[1:] == first[:-1] + 1
        first = first[~triple]
    a, b = order[first], order[first + 1]
    edges = np.stack([ecell[a], ecell[b]], axis=1)
    nodes = np.stack([en[a], en[b]], axis=1)
    length = np.linalg.norm(ref[nodes[:, 0, 1]] - ref[nodes[:, 0, 0]], axis=1)
    return {"edges": edges, "nodes": nodes, "length": length}


def edge_midplane(topo, coords):
    """Mid-plane end points (Ne, 2, 2) of every interior edge for node coordinates."""
    n = topo["nodes"]
    return 0.5 * (coords[n[:, 0, :]] + coords[n[:, 1, :]])


def _nearest(points, queries, h):
    """Index of and distance to the nearest point for each query (grid buckets of size h,
    searching the 3x3 neighbourhood; falls back to brute force for misses)."""
    idx = np.full(len(queries), -1, dtype=np.int64)
    dist = np.full(len(queries), np.inf)
    if len(points) == 0 or len(queries) == 0:
        return idx, dist
    origin = points.min(axis=0)
    pk = np.floor((points - origin) / h).astype(np.int64)
    buckets = {}
    for i, key in enumerate(map(tuple, pk)):
        buckets.setdefault(key, []).append(i)
    buckets = {k: np.array(v) for k, v in buckets.items()}
    qk = np.floor((queries - origin) / h).astype(np.int64)
    for j, (kx, ky) in enumerate(qk):
        cand = [buckets[(kx + dx, ky + dy)] for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                if (kx + dx, ky + dy) in buckets]
        if cand:
            c = np.concatenate(cand)
            d = np.linalg.norm(points[c] - queries[j], axis=1)
            k = int(np.argmin(d))
            idx[j], dist[j] = c[k], d[k]
    miss = np.nonzero(idx < 0)[0]
    for j in miss:  # far from every bucket (e.g. a flying fragment's joint): brute force
        d = np.linalg.norm(points - queries[j], axis=1)
        k = int(np.argmin(d))
        idx[j], dist[j] = k, d[k]
    return idx, dist


def match_joints(topo, coords, joint_coordinates, tol=0.25):
    """Match each written joint to the interior edge whose mid-plane (mean of the two
    cells' edge nodes at 'coords') has the nearest mid-point.

    Returns (edge index per joint, -1 when no edge lies within tol * edge length;
             relative mismatch per joint).
    """
    nj = len(joint_coordinates)
    if nj == 0 or len(topo["edges"]) == 0:
        return np.full(nj, -1, dtype=np.int64), np.full(nj, np.inf)
    mid = edge_midplane(topo, coords).mean(axis=1)
    jmid = joint_coordinates.mean(axis=1)
    h = float(np.median(topo["length"])) or 1.0
    idx, dist = _nearest(mid, jmid, h)
    rel = dist / np.maximum(topo["length"][idx], 1e-300)
    idx = np.where(rel <= tol, idx, -1)
    return idx, rel


def fragment_labels(ncells, topo, broken_edges):
    """Fragment id per cell: connected components of cells joined by interior edges
    that are not broken. Ids are 0..F-1, ordered by decreasing size (0 = largest).

    broken_edges: boolean mask over topo['edges'] (or an index array).
    """
    edges = topo["edges"]
    keep = np.ones(len(edges), dtype=bool)
    keep[broken_edges] = False
    i, j = edges[keep, 0], edges[keep, 1]
    labels = np.arange(ncells)
    while True:
        li, lj = labels[i], labels[j]
        m = np.minimum(li, lj)
        new = labels.copy()
        np.minimum.at(new, li, m)        # hook roots onto the smaller label
        np.minimum.at(new, lj, m)
        while True:                      # pointer jumping
            nxt = new[new]
            if np.array_equal(nxt, new):
                break
            new = nxt
        if np.array_equal(new, labels):
            break
        labels = new
    _, inv, counts = np.unique(labels, return_inverse=True, return_counts=True)
    rank = np.empty(len(counts), dtype=np.int64)
    rank[np.lexsort((np.arange(len(counts)), -counts))] = np.arange(len(counts))
    return rank[inv.reshape(-1)]


# --------------------------------------------------------------------------
# Plot helpers shared by the tools
# --------------------------------------------------------------------------
def time_unit(tmax):
    """(factor, label) to show times up to tmax seconds: ms, µs or ns."""
    tmax = abs(float(tmax)) if np.isfinite(tmax) else 0.0
    if tmax >= 0.5e-3:
        return 1e3, "ms"
    if tmax >= 0.5e-6:
        return 1e6, "\u00b5s"
    if tmax > 0:
        return 1e9, "ns"
    return 1e3, "ms"


def length_unit(peak):
    """(factor, label) for a length of magnitude 'peak' metres: m, mm or µm."""
    peak = abs(float(peak)) if np.isfinite(peak) else 0.0
    if peak >= 0.1:
        return 1.0, "m"
    if peak >= 1e-4 or peak == 0.0:
        return 1e3, "mm"
    return 1e6, "\u00b5m"


def argument_parser(doc):
    """The tools' argparse parser: first paragraph of the docstring as the
    description, the rest as the epilog."""
    import argparse
    return argparse.ArgumentParser(description=doc.split("\n\n")[0],
                                   formatter_class=argparse.RawDescriptionHelpFormatter,
                                   epilog="\n\n".join(doc.split("\n\n")[1:]))


def save_figure(fig, png, dpi=120):
    """Write fig to png and release it (the tools draw many figures in one
    process, e.g. sweep.py)."""
    import matplotlib.pyplot as plt
    fig.savefig(png, dpi=dpi)
    plt.close(fig)


def add_reference_arguments(ap, reference_help):
    """The options of a tool that overlays a second run: --reference OTHER_DIR
    (reference_help says how it is drawn), --label and --ref-label."""
    ap.add_argument("--reference", metavar="OTHER_DIR", help=reference_help)
    ap.add_argument("--label", help="legend label of this run (default: directory name)")
    ap.add_argument("--ref-label", help="legend label of the reference (default: directory name)")


def run_labels(args):
    """(label, reference label) of args.output_dir and args.reference (None
    without one): --label / --ref-label, else the directory names, the
    reference's whole path where the two names are the same."""
    name = os.path.basename(os.path.normpath(args.output_dir))
    rname = os.path.basename(os.path.normpath(args.reference)) if args.reference else None
    if rname == name and args.reference:
        rname = args.reference
    return args.label or name, args.ref_label or rname


def use_agg():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
