#!/usr/bin/python3
"""Render the deformed FEM-DEM mesh and its cracks at one or more output steps.

Cells are drawn as filled triangles at their current coordinates (or at
reference + S * displacement with --scale S), lightly coloured by fragment
(when the step has a per-cell 'fragment' dataset or a fragments_NNNNNNNN.csv
exists for it; fragments are then recomputed as the groups of cells still
joined, and their count is compared with the CSV), else by region (when there
are several), else in a neutral grey; --color forces a choice. Damaged joints
are line segments coloured by damage (a joint's largest point's, colorbar);
broken joints (every point broken, decision 28: fields.h5's joints/broken; in
older files damage >= 1) are black and thicker. With --times t1,t2,... the output step nearest each
time is drawn in its own panel (a row or grid), titled with its time, like the
paper's crack sequences. --report prints one line of counts per panel
(key=value) for scripts and tests.

3D runs (tetrahedra and triangular joints, docs/OUTPUT.md "3D meshes") are
recognised from fields.h5 and drawn as a grid: one row per view of --views
(default top,bottom,section), one column per time of --times. The plate's
normal is its thinnest direction (--normal x|y|z to choose):
  top      the plate seen from the +normal side (the impact side of
           examples/plate-bullet, normal z): the cells' boundary faces turned to
           the viewer (the plate's and the projectile's outline, lightly
           coloured by region), then every joint triangle with damage > 0
           projected onto the plate's plane, coloured by damage (its largest
           point's: 1, the colour bar's end, once one point is broken), broken
           ones (every point broken, decision 28) black, the ones
           nearest the viewer drawn last; a crack face across the plate shows
           as a line;
  bottom   the same from the -normal side (the back), mirrored as seen from
           behind (the horizontal axis runs right to left);
  section  the plane --section-axis = --section-at (default: the second
           in-plane axis, y for normal z, through the mesh's centre), which
           must contain the normal: the cells it cuts (polygons) and the
           joint triangles it cuts as segments, coloured as above.
--xlim/--ylim set the plan views' ranges of the two in-plane axes (x, y for
normal z; the section shares its horizontal one), --zlim the section's range
along the normal, --scale magnifies the
displacement, --color region|neutral (no fragment colouring in 3D), --mirror x,y
draws a model of a symmetric part (examples/plate-bullet-fine's quarter, planes
x = 0 and y = 0) reflected in those planes: the whole plate (the counts of
--report stay the model's own; the drawn ones count the reflections). --report
adds per panel damaged/broken joint triangles (damaged: not broken, damage > 0;
opened: those of them with a broken point), top_drawn/bottom_drawn,
section_joints/section_broken (segments), section_cells and
section_max_offset (largest distance of a segment end from the plane).

Examples
    /usr/bin/python3 render_cracks.py out                       # last step
    /usr/bin/python3 render_cracks.py out --times 0.002e-3,0.01e-3,0.02e-3,0.1e-3,0.2e-3 \\
        --xlim 0.95,1.05 --ylim -0.005,0.025
    /usr/bin/python3 render_cracks.py out --step 20000 --scale 20 --report -o crack.png
    /usr/bin/python3 render_cracks.py output/plate-bullet --times 1e-4,5e-4,2e-3 \
        --views top,bottom,section --section-axis y --section-at 0 --xlim -0.03,0.03 \
        --ylim -0.03,0.03 --zlim -0.006,0.004                  # 3D: 3 views x 3 times
"""

import argparse
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fdem_io  # noqa: E402

NEUTRAL = (0.86, 0.87, 0.89)


def parse_pair(text, what):
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise fdem_io.FdemIOError("%s '%s' must be two numbers 'a,b'" % (what, text))
    if not b > a:
        raise fdem_io.FdemIOError("%s '%s': the second value must be larger" % (what, text))
    return a, b


def parse_times(text):
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise fdem_io.FdemIOError("--times '%s' must be a comma-separated list of times (s)" % text)


def light(colors, amount=0.55):
    """Blend RGB colours toward white."""
    c = np.asarray(colors, dtype=float)[..., :3]
    return c + (1.0 - c) * amount


def palette(n, first_neutral=False):
    """n light colours from tab10 (grey skipped); optionally the first one neutral."""
    import matplotlib
    base = [c for i, c in enumerate(matplotlib.colormaps["tab10"].colors) if i != 7]
    cols = [base[i % len(base)] for i in range(n)]
    out = light(np.array(cols).reshape(-1, 3))
    if first_neutral and n:
        out[0] = NEUTRAL
    return out


def choose_steps(ff, step=None, time=None, times=None):
    """List of (StepInfo, requested time or None)."""
    if step is not None:
        return [(ff.find_step(step), None)]
    if time is not None:
        times = [time]
    if times:
        out = []
        for t in times:
            s = ff.nearest_step(t)
            if len(ff.steps) > 1:
                spacing = np.median(np.diff([x.time for x in ff.steps]))
                if abs(s.time - t) > max(spacing, 0.0):
                    print("warning: requested t=%.6g s is far from the nearest output step %d "
                          "(t=%.6g s)" % (t, s.step, s.time), file=sys.stderr)
            out.append((s, t))
        picked = [s.step for s, _ in out]
        if len(set(picked)) < len(picked):
            print("warning: several requested times map to the same output step(s) %s"
                  % sorted(set(p for p in picked if picked.count(p) > 1)), file=sys.stderr)
        return out
    return [(ff.last_step(), None)]


def layout(n, aspect, cols=None):
    """(nrows, ncols) of n panels of width/height 'aspect': figure near 2:1, few empty slots."""
    if cols:
        ncols = max(1, min(int(cols), n))
    else:
        best = None
        for nc in range(1, n + 1):
            nr = -(-n // nc)
            score = abs(np.log(nc * aspect / nr / 2.0)) + 1.0 * (nr * nc - n)
            if best is None or score < best[0]:
                best = (score, nc)
        ncols = best[1]
    return -(-n // ncols), ncols


class Renderer:
    """Reads an output directory once and renders/reports steps from it."""

    def __init__(self, outdir):
        self.outdir = outdir
        self.ff = fdem_io.FieldsFile(outdir)
        self.mesh = self.ff.mesh()
        self._topo = None
        self.frag_files = fdem_io.fragment_files(outdir)

    @property
    def topo(self):
        if self._topo is None:
            self._topo = fdem_io.mesh_topology(self.mesh)
        return self._topo

    def fragment_csv(self, info):
        if info.step in self.frag_files:
            return self.frag_files[info.step]
        # tolerate files numbered by output index rather than by step
        if set(self.frag_files) == set(range(len(self.ff.steps))) and len(self.ff.steps) > 1:
            return self.frag_files.get(info.index)
        return None

    def panel_data(self, info, scale=1.0, color="auto", need_fragments=False):
        """Everything needed to draw (and count) one step."""
        d = self.ff.read_step(info)
        ref = self.mesh["reference"]
        coords, disp = d.get("coordinates"), d.get("displacement")
        if coords is None and disp is None:
            raise fdem_io.FdemIOError("step %d in '%s' has neither coordinates nor displacement"
                                      % (info.step, self.ff.path))
        if scale == 1.0:
            x = coords if coords is not None else ref + disp
        else:
            if disp is None:
                disp = coords - ref
            x = ref + scale * disp
        current = coords if coords is not None else ref + disp
        jd = d["joint_damage"]
        jc = d["joint_coordinates"]
        broken = d["joint_broken"]
        p = {"info": info, "x": x, "joint_damage": jd, "broken": broken, "unmatched": 0}

        frag_csv = self.fragment_csv(info)
        have_field = d.get("fragment") is not None and np.size(d["fragment"]) == len(self.mesh["cells"])
        want_frag = color == "fragment" or (color == "auto" and (have_field or frag_csv))
        need_match = scale != 1.0 or ((want_frag or need_fragments) and not have_field)
        edge_idx = None
        if need_match and len(jd):
            edge_idx, rel = fdem_io.match_joints(self.topo, current, jc)
            p["unmatched"] = int(np.sum(edge_idx < 0))
            if p["unmatched"]:
                print("warning: step %d: %d of %d joints match no mesh edge (nearest mismatch up "
                      "to %.3g edge lengths); drawn at their written position"
                      % (info.step, p["unmatched"], len(jd), np.max(rel)), file=sys.stderr)
        # joint segments in the drawn configuration
        if scale != 1.0 and len(jd):
            seg = jc.copy()
            ok = edge_idx >= 0
            seg[ok] = fdem_io.edge_midplane(self.topo, x)[edge_idx[ok]]
        else:
            seg = jc
        p["segments"] = seg

        labels = None
        if have_field:
            labels = np.rint(np.asarray(d["fragment"], float)).astype(int)
            p["fragment_source"] = "field"
        elif want_frag or need_fragments:
            be = edge_idx[(edge_idx >= 0) & broken] if edge_idx is not None else np.zeros(0, int)
            labels = fdem_io.fragment_labels(len(self.mesh["cells"]), self.topo, be)
            p["fragment_source"] = "computed"
        if labels is not None:
            p["fragments"] = int(len(np.unique(labels)))
        p["labels"] = labels
        if frag_csv:
            try:
                p["fragments_csv"] = fdem_io.read_fragments(frag_csv).nrows
            except fdem_io.FdemIOError as exc:
                print("warning: %s" % exc, file=sys.stderr)

        region = self.mesh["region"]
        mode = color
        if mode == "auto":
            mode = "fragment" if labels is not None and want_frag else (
                "region" if len(np.unique(region)) > 1 else "neutral")
        if mode == "fragment":
            if labels is None:
                raise fdem_io.FdemIOError("no fragment information for step %d" % info.step)
            # colour of a fragment from its lowest cell index (stable between panels while
            # the fragment survives); the largest fragment neutral
            _, lab = np.unique(labels, return_inverse=True)
            lab = lab.reshape(-1)
            nf = lab.max() + 1
            first = np.full(nf, len(lab))
            np.minimum.at(first, lab, np.arange(len(lab)))
            cols = palette(9)[(first * 7919) % 9]
            cols[np.argmax(np.bincount(lab))] = NEUTRAL
            face = cols[lab]
        elif mode == "region":
            _, reg = np.unique(region, return_inverse=True)
            face = palette(reg.max() + 1)[reg.reshape(-1)]
        else:
            face = np.tile(NEUTRAL, (len(region), 1))
        p["face"] = face
        p["color_mode"] = mode
        return p


def draw_panel(ax, mesh, p, view, edge_width, min_damage, cmap, norm, unit_fac, unit):
    from matplotlib.collections import LineCollection, PolyCollection
    tri = p["x"][mesh["cells"]]
    ew = edge_width
    pc = PolyCollection(tri, facecolors=p["face"], edgecolors="0.45" if ew > 0 else "face",
                        linewidths=ew if ew > 0 else 0.0, antialiaseds=ew > 0)
    ax.add_collection(pc)
    jd, broken, seg = p["joint_damage"], p["broken"], p["segments"]
    dmg = (~broken) & (jd >= min_damage) & (jd > 0)
    if dmg.any():
        order = np.argsort(jd[dmg])
        lc = LineCollection(seg[dmg][order], array=jd[dmg][order], cmap=cmap, norm=norm,
                            linewidths=1.2, zorder=3)
        ax.add_collection(lc)
    if broken.any():
        ax.add_collection(LineCollection(seg[broken], colors="k", linewidths=2.0, zorder=4))
    ax.set_xlim(*view[0])
    ax.set_ylim(*view[1])
    ax.set_aspect("equal")
    t = p["info"].time
    ax.set_title("t = %.4g %s  (step %d)" % (t * unit_fac, unit, p["info"].step), fontsize=10)
    ax.tick_params(labelsize=7)
    mid = seg.mean(axis=1) if len(seg) else np.zeros((0, 2))
    inside = ((mid[:, 0] >= view[0][0]) & (mid[:, 0] <= view[0][1]) &
              (mid[:, 1] >= view[1][0]) & (mid[:, 1] <= view[1][1]))
    p["broken_in_view"] = int(np.sum(inside & broken))
    p["damaged_drawn"] = int(np.sum(inside & dmg))
    cen = tri.mean(axis=1)
    p["cells_in_view"] = int(np.sum((cen[:, 0] >= view[0][0]) & (cen[:, 0] <= view[0][1]) &
                                    (cen[:, 1] >= view[1][0]) & (cen[:, 1] <= view[1][1])))


def render(outdir, png, step=None, time=None, times=None, xlim=None, ylim=None, scale=1.0,
           color="auto", edges=None, min_damage=0.0, cmap="plasma_r", cols=None, dpi=160,
           title=None, report=False):
    """Render and return a list of per-panel count dicts (see --report)."""
    plt = fdem_io.use_agg()
    from matplotlib.colors import Normalize
    r = Renderer(outdir)
    try:
        chosen = choose_steps(r.ff, step, time, times)
        panels = [r.panel_data(info, scale, color, need_fragments=report) for info, _ in chosen]
    finally:
        r.ff.close()
    allx = np.concatenate([p["x"] for p in panels])
    if len(allx) == 0:
        raise fdem_io.FdemIOError("'%s' has an empty mesh" % r.ff.path)
    lo, hi = allx.min(axis=0), allx.max(axis=0)
    pad = 0.02 * (hi - lo).max()
    view = [xlim or (lo[0] - pad, hi[0] + pad), ylim or (lo[1] - pad, hi[1] + pad)]
    aspect = (view[0][1] - view[0][0]) / (view[1][1] - view[1][0])
    nr, nc = layout(len(panels), aspect, cols)
    pw = min(7.0, 15.0 / nc)
    ph = max(1.2, pw / aspect) + 0.45
    fig, axes = plt.subplots(nr, nc, figsize=(pw * nc + 1.0, ph * nr + (0.4 if title else 0.0)),
                             squeeze=False, constrained_layout=True)
    unit_fac, unit = fdem_io.time_unit(max(abs(p["info"].time) for p in panels))
    norm = Normalize(0.0, 1.0)
    for k, p in enumerate(panels):
        ax = axes[k // nc, k % nc]
        ew = edges
        if ew is None:   # thin edges when few cells are in view
            x = p["x"][r.mesh["cells"]].mean(axis=1)
            nin = np.sum((x[:, 0] >= view[0][0]) & (x[:, 0] <= view[0][1]) &
                         (x[:, 1] >= view[1][0]) & (x[:, 1] <= view[1][1]))
            ew = 0.15 if nin <= 4000 else 0.0
        draw_panel(ax, r.mesh, p, view, ew, min_damage, cmap, norm, unit_fac, unit)
        if k // nc == nr - 1 or k + nc >= len(panels):
            ax.set_xlabel("x (m)", fontsize=8)
        if k % nc == 0:
            ax.set_ylabel("y (m)", fontsize=8)
    for k in range(len(panels), nr * nc):
        axes[k // nc, k % nc].set_visible(False)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, ax=axes.ravel().tolist(), shrink=0.9 if nr > 1 else 1.0,
                      aspect=30 if nr > 1 else 12, pad=0.01)
    cb.set_label("joint damage, largest point's (black: broken at every point)")
    if title:
        fig.suptitle(title)
    fdem_io.save_figure(fig, png, dpi=dpi)

    stats = []
    for k, p in enumerate(panels):
        s = {"panel": k, "step": p["info"].step, "time": p["info"].time,
             "requested_time": chosen[k][1], "cells": len(r.mesh["cells"]),
             "cells_in_view": p["cells_in_view"], "joints": len(p["joint_damage"]),
             "damaged": int(np.sum(~p["broken"] & (p["joint_damage"] > 0))),
             "opened": int(np.sum(~p["broken"] & (p["joint_damage"] >= fdem_io.BROKEN_DAMAGE))),
             "broken": int(np.sum(p["broken"])), "broken_in_view": p["broken_in_view"],
             "damaged_drawn": p["damaged_drawn"], "unmatched": p["unmatched"],
             "color": p["color_mode"]}
        if "fragments" in p:
            s["fragments"] = p["fragments"]
            s["fragment_source"] = p["fragment_source"]
        if "fragments_csv" in p:
            s["fragments_csv"] = p["fragments_csv"]
        stats.append(s)
    return stats


# --------------------------------------------------------------------------
# 3D runs (tetrahedra, triangular joints; OUTPUT.md "3D meshes")
# --------------------------------------------------------------------------
AXES = "xyz"
VIEWS_3D = ("top", "bottom", "section")


def parse_views(text):
    views = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in views if v not in VIEWS_3D]
    if not views or bad:
        raise fdem_io.FdemIOError("--views '%s': give a comma-separated list of %s"
                                  % (text, ", ".join(VIEWS_3D)))
    return views


def parse_mirror(text):
    """--mirror x,y: the axis indices of the planes (none when not given)."""
    if not text:
        return ()
    names = [t.strip() for t in text.split(",")]
    if any(n not in list(AXES) for n in names) or len(set(names)) != len(names):
        fdem_io.fail("--mirror '%s': give distinct axes among %s, comma separated (x,y: the planes "
                     "x = 0 and y = 0)" % (text, ", ".join(AXES)))
    return tuple(AXES.index(n) for n in names)


def plan_axes(normal):
    """The two in-plane axes (horizontal, vertical of the plan views) of a plate of normal axis n."""
    return [a for a in range(3) if a != normal]


def boundary_faces(cells, ref):
    """Faces of the tetrahedra that no other tetrahedron shares (matched by reference
    vertex position, the exploded mesh): (Nf, 3) output nodes, oriented outwards at
    the reference, and the cell of each."""
    span = float(np.ptp(ref, axis=0).max()) or 1.0
    _, vid = np.unique(np.rint(ref / (1e-9 * span)).astype(np.int64), axis=0, return_inverse=True)
    vid = vid.reshape(-1)
    loc = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]])   # face k: opposite vertex k
    fn = cells[:, loc].reshape(-1, 3)
    fcell = np.repeat(np.arange(len(cells)), 4)
    key = np.sort(vid[fn], axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    once = cnt[inv.reshape(-1)] == 1
    fn, fcell = fn[once], fcell[once]
    opp = cells.reshape(-1)[once]                  # vertex k of the cell: opposite face k
    p = ref[fn]
    nrm = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    inward = np.einsum("ij,ij->i", nrm, ref[opp] - p[:, 0]) > 0
    fn[inward] = fn[inward][:, ::-1]
    return fn, fcell


def plane_cut(points, level):
    """Cut polygons of simplices (N, k, 3) (k = 3 triangles, 4 tetrahedra) by the plane
    'level' = 0 (level: (N, k) signed distances): list of (index, (m, 3) points) with m = 2
    for a triangle (a segment), 3 or 4 for a tetrahedron (ordered around the polygon)."""
    k = points.shape[1]
    pos = level >= 0
    cut = np.nonzero(pos.any(axis=1) & ~pos.all(axis=1))[0]
    out = []
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    for c in cut:
        d, x, s = level[c], points[c], pos[c]
        pts = np.array([x[i] + (x[j] - x[i]) * (d[i] / (d[i] - d[j])) for i, j in pairs if s[i] != s[j]])
        if len(pts) == 4:   # a quadrilateral: order its corners around their mean
            m = pts.mean(axis=0)
            u = pts[0] - m
            w = np.cross(np.cross(u, pts[1] - m), u)
            ang = np.arctan2((pts - m) @ w / (np.linalg.norm(w) or 1.0), (pts - m) @ u)
            pts = pts[np.argsort(ang)]
        out.append((c, pts))
    return out


def reflect(points, mirror):
    """points (..., 3) followed by their reflections in the planes axis = 0 of `mirror`
    (axis indices; each doubles the set, along the first axis)."""
    for a in mirror:
        r = points.copy()
        r[..., a] *= -1.0
        points = np.concatenate([points, r])
    return points


def mirror_mesh(mesh, mirror):
    """The tetrahedral mesh with its reflections in the planes of `mirror` (reflect):
    nodes, cells (renumbered copies) and regions; nodes on a plane coincide with
    their reflections, so boundary_faces finds the faces there inside."""
    ref, cells, region = mesh["reference"], mesh["cells"], mesh["region"]
    for a in mirror:
        cells = np.concatenate([cells, cells + len(ref)])
        ref = reflect(ref, [a])
        region = np.concatenate([region, region])
    return dict(mesh, reference=ref, cells=cells, region=region)


def panel_data_3d(ff, mesh, info, views, sec_axis, sec_at, scale, mirror=()):
    """Geometry and counts of one step for every requested view; `mesh` is
    mirror_mesh's when `mirror` names planes."""
    d = ff.read_step_3d(info)
    ref = mesh["reference"]
    x = ref + scale * (reflect(d["coordinates"], mirror) - ref)
    jd, broken = d["joint_damage"], d["joint_broken"]
    counts = {"joints": len(jd), "damaged": int(np.sum(~broken & (jd > 0))),
              "opened": int(np.sum(~broken & (jd >= fdem_io.BROKEN_DAMAGE))), "broken": int(np.sum(broken))}
    jref = reflect(d["joint_reference"], mirror)
    jx = jref + scale * (reflect(d["joint_coordinates"], mirror) - jref)
    copies = 2 ** len(mirror)
    jd, broken = np.tile(jd, copies), np.tile(broken, copies)
    p = {"info": info, "x": x, "joint_x": jx, "joint_damage": jd, "broken": broken, "counts": counts}
    if "section" in views:
        tets = x[mesh["cells"]]
        p["cell_cut"] = plane_cut(tets, tets[:, :, sec_axis] - sec_at)
        p["joint_cut"] = plane_cut(jx, jx[:, :, sec_axis] - sec_at) if len(jd) else []
    return p


def draw_plan(ax, p, faces, face_color, normal, side, min_damage, cmap, norm, edge_width):
    """A plan view from the +normal side ('top', the impact side) or the -normal side
    ('bottom', mirrored as seen from behind): the boundary faces turned to the viewer,
    then the damaged joint triangles in projection, nearest to the viewer last."""
    from matplotlib.collections import PolyCollection
    a, b = plan_axes(normal)
    sgn = 1.0 if side == "top" else -1.0
    fn, fcell = faces
    fx = p["x"][fn]
    nz = np.cross(fx[:, 1] - fx[:, 0], fx[:, 2] - fx[:, 0])[:, normal] * sgn
    vis = nz > 0
    order = np.argsort(sgn * fx[vis][:, :, normal].mean(axis=1))
    ax.add_collection(PolyCollection(fx[vis][order][:, :, [a, b]], facecolors=face_color[fcell[vis]][order],
                                     edgecolors="0.6" if edge_width > 0 else "face",
                                     linewidths=edge_width, zorder=1))
    jd, broken, jx = p["joint_damage"], p["broken"], p["joint_x"]
    drawn = broken | ((jd > 0) & (jd >= min_damage))
    if drawn.any():
        idx = np.nonzero(drawn)[0]
        idx = idx[np.argsort(sgn * jx[idx][:, :, normal].mean(axis=1), kind="stable")]
        cols = np.asarray(cmap(norm(jd[idx])))
        cols[broken[idx]] = (0.0, 0.0, 0.0, 1.0)
        # edges in the face colour: a crack face across the plate projects to a line
        ax.add_collection(PolyCollection(jx[idx][:, :, [a, b]], facecolors=cols, edgecolors=cols,
                                         linewidths=0.8, zorder=3))
    if side == "bottom":
        ax.invert_xaxis()
    return {"drawn": int(drawn.sum()), "drawn_broken": int((drawn & broken).sum())}


def draw_section(ax, p, face_color, horiz, normal, sec_axis, sec_at, min_damage, cmap, norm, edge_width):
    """The section by the plane (section axis) = sec_at: the cut cells (polygons), the cut
    damaged joints (segments) over them."""
    from matplotlib.collections import LineCollection, PolyCollection
    if p["cell_cut"]:
        ax.add_collection(PolyCollection([q[:, [horiz, normal]] for _, q in p["cell_cut"]],
                                         facecolors=face_color[[c for c, _ in p["cell_cut"]]],
                                         edgecolors="0.6" if edge_width > 0 else "face",
                                         linewidths=edge_width, zorder=1))
    jd, broken = p["joint_damage"], p["broken"]
    cuts = [(j, q) for j, q in p["joint_cut"] if broken[j] or (jd[j] > 0 and jd[j] >= min_damage)]
    cuts.sort(key=lambda jq: jd[jq[0]])
    if cuts:
        j = np.array([c for c, _ in cuts])
        cols = np.asarray(cmap(norm(jd[j])))
        cols[broken[j]] = (0.0, 0.0, 0.0, 1.0)
        ax.add_collection(LineCollection([q[:, [horiz, normal]] for _, q in cuts], colors=cols,
                                         linewidths=np.where(broken[j], 2.0, 1.2), zorder=3))
    j = np.array([c for c, _ in cuts], dtype=int)
    off = max((float(np.abs(q[:, sec_axis] - sec_at).max()) for _, q in cuts), default=0.0)
    return {"section_cells": len(p["cell_cut"]), "section_joints": len(cuts),
            "section_broken": int(broken[j].sum()) if len(j) else 0, "section_max_offset": off}


def render_3d(outdir, png, step=None, time=None, times=None, views=VIEWS_3D, normal=None,
              section_axis=None, section_at=None, xlim=None, ylim=None, zlim=None, scale=1.0, color="auto",
              edges=None, min_damage=0.0, cmap="plasma_r", dpi=160, title=None, mirror=()):
    """Render a 3D run: one row per view, one column per time (reflected in the planes
    axis = 0 of `mirror`). Returns per-panel count dicts."""
    plt = fdem_io.use_agg()
    import matplotlib
    from matplotlib.colors import Normalize
    ff = fdem_io.FieldsFile(outdir)
    try:
        mesh = ff.mesh_3d()
        cells_model = len(mesh["region"])
        if len(mesh["reference"]) == 0:
            raise fdem_io.FdemIOError("'%s' has an empty mesh" % ff.path)
        mesh = mirror_mesh(mesh, mirror)
        ref = mesh["reference"]
        lo, hi = ref.min(axis=0), ref.max(axis=0)
        if normal is None:   # a plate: its thinnest direction
            normal = int(np.argmin(hi - lo))
        a, b = plan_axes(normal)
        if section_axis is None:
            section_axis = b
        if section_axis == normal:
            raise fdem_io.FdemIOError("--section-axis %s is the plate's normal (--normal %s): the "
                                      "section plane must contain the normal"
                                      % (AXES[section_axis], AXES[normal]))
        if section_at is None:
            section_at = 0.5 * (lo[section_axis] + hi[section_axis])
            if abs(section_at) < 1e-12 * (hi - lo).max():   # a symmetric mesh: say 0, not 1e-18
                section_at = 0.0
        horiz = a if section_axis == b else b
        faces = boundary_faces(mesh["cells"], ref) if ("top" in views or "bottom" in views) else None
        chosen = choose_steps(ff, step, time, times)
        panels = [panel_data_3d(ff, mesh, info, views, section_axis, section_at, scale, mirror)
                  for info, _ in chosen]
    finally:
        ff.close()
    region = mesh["region"]
    if color == "fragment":
        raise fdem_io.FdemIOError("--color fragment is 2D only; use region or neutral in 3D")
    mode = "region" if color == "region" or (color == "auto" and len(np.unique(region)) > 1) else "neutral"
    if mode == "region":
        _, reg = np.unique(region, return_inverse=True)
        face_color = palette(reg.max() + 1)[reg.reshape(-1)]
    else:
        face_color = np.tile(NEUTRAL, (len(region), 1))
    allx = np.concatenate([p["x"] for p in panels])
    lo, hi = allx.min(axis=0), allx.max(axis=0)
    pad = 0.02 * (hi - lo).max()
    rng = {k: (lo[k] - pad, hi[k] + pad) for k in range(3)}
    if xlim:
        rng[a] = xlim
    if ylim:
        rng[b] = ylim
    if zlim:
        rng[normal] = zlim
    box = {"top": (a, b), "bottom": (a, b), "section": (horiz, normal)}
    cm = matplotlib.colormaps[cmap]
    norm = Normalize(0.0, 1.0)
    ncols = len(panels)
    pw = min(5.0, 15.0 / ncols)
    extent = {k: rng[k][1] - rng[k][0] for k in range(3)}
    heights = [max(1.5, pw * extent[box[v][1]] / extent[box[v][0]]) for v in views]
    fig, axes = plt.subplots(len(views), ncols, figsize=(pw * ncols + 1.2, sum(heights) + 0.5 * len(views)),
                             squeeze=False, constrained_layout=True,
                             gridspec_kw={"height_ratios": heights})
    unit_fac, unit = fdem_io.time_unit(max(abs(p["info"].time) for p in panels))
    ew = edges if edges is not None else (0.1 if len(region) <= 20000 else 0.0)
    label = {"top": "from +%s (impact side)" % AXES[normal], "bottom": "from -%s (back)" % AXES[normal],
             "section": "section %s = %.4g m" % (AXES[section_axis], section_at)}
    stats = []
    for k, p in enumerate(panels):
        s = {"panel": k, "step": p["info"].step, "time": p["info"].time,
             "requested_time": chosen[k][1], "cells": cells_model, **p["counts"], "color": mode}
        for r, v in enumerate(views):
            ax = axes[r, k]
            if v == "section":
                got = draw_section(ax, p, face_color, horiz, normal, section_axis, section_at,
                                   min_damage, cm, norm, ew)
                s.update(got)
            else:
                got = draw_plan(ax, p, faces, face_color, normal, v, min_damage, cm, norm, ew)
                s.update({"%s_drawn" % v: got["drawn"], "%s_drawn_broken" % v: got["drawn_broken"]})
            h, w = box[v]
            ax.set_xlim(*(rng[h][::-1] if v == "bottom" else rng[h]))
            ax.set_ylim(*rng[w])
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
            ax.set_title("%s, t = %.4g %s (step %d)" % (label[v], p["info"].time * unit_fac, unit,
                                                          p["info"].step), fontsize=9)
            ax.set_xlabel("%s (m)" % AXES[h], fontsize=8)
            if k == 0:
                ax.set_ylabel("%s (m)" % AXES[w], fontsize=8)
        stats.append(s)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cm)
    cb = fig.colorbar(sm, ax=axes.ravel().tolist(), shrink=0.9, aspect=30, pad=0.01)
    cb.set_label("joint damage, largest point's (black: broken at every point)")
    if title:
        fig.suptitle(title)
    fdem_io.save_figure(fig, png, dpi=dpi)
    return stats


def join_negative_values(argv, options=("--xlim", "--ylim", "--times", "--time", "--scale",
                                        "--section-at", "--zlim")):
    """Let '--ylim -0.003,0.03' work: argparse would take '-0.003,0.03' for an option."""
    out, k = [], 0
    while k < len(argv):
        a = argv[k]
        if a in options and k + 1 < len(argv) and re.match(r"-[0-9.]", argv[k + 1]):
            out.append(a + "=" + argv[k + 1])
            k += 2
        else:
            out.append(a)
            k += 1
    return out


def main():
    ap = fdem_io.argument_parser(__doc__)
    ap.add_argument("output_dir", help="solver output directory containing fields.h5")
    sel = ap.add_mutually_exclusive_group()
    sel.add_argument("--step", type=int, metavar="N", help="output step number (default: last)")
    sel.add_argument("--time", type=float, metavar="T", help="time (s): nearest output step")
    sel.add_argument("--times", metavar="T1,T2,...", help="times (s): one panel per nearest step")
    ap.add_argument("--xlim", metavar="A,B", help="x range of the view (m)")
    ap.add_argument("--ylim", metavar="C,D", help="y range of the view (m)")
    ap.add_argument("--scale", type=float, default=1.0, metavar="S",
                    help="displacement magnification: draw X + S*u (default 1)")
    ap.add_argument("--color", choices=["auto", "fragment", "region", "neutral"], default="auto",
                    help="cell colouring (default auto: fragment, else region, else neutral)")
    ap.add_argument("--edges", type=float, metavar="W",
                    help="cell edge line width (0: none; default 0.15 if <= 4000 cells in view)")
    ap.add_argument("--min-damage", type=float, default=0.0, metavar="D",
                    help="draw damaged joints with damage >= D only (default 0)")
    ap.add_argument("--cmap", default="plasma_r", help="colormap of joint damage")
    ap.add_argument("--cols", type=int, help="panels per row (default: chosen from the aspect)")
    ap.add_argument("--dpi", type=int, default=160)
    ap.add_argument("--title", help="figure title")
    ap.add_argument("--report", action="store_true",
                    help="print key=value counts per panel (joints, broken, fragments, ...)")
    ap.add_argument("-o", "--output", help="PNG to write (default OUTPUT_DIR/cracks.png)")
    g3 = ap.add_argument_group("3D runs (tetrahedra)")
    g3.add_argument("--views", default=",".join(VIEWS_3D), metavar="V1,V2,...",
                    help="rows of the figure, from top, bottom, section (default all three)")
    g3.add_argument("--normal", choices=list(AXES),
                    help="the plate's normal axis (default: the mesh's thinnest direction)")
    g3.add_argument("--section-axis", choices=list(AXES),
                    help="the section plane is AXIS = --section-at (default: the second in-plane "
                         "axis, y for a plate of normal z)")
    g3.add_argument("--section-at", type=float, metavar="V",
                    help="position of the section plane (m; default: the mesh's centre)")
    g3.add_argument("--zlim", metavar="E,F",
                    help="the section's range along the normal (m; default: the whole mesh)")
    g3.add_argument("--mirror", metavar="A1,A2",
                    help="reflect the model in the planes A = 0 (axes x, y, z) before drawing: "
                         "the whole of a symmetric part (x,y: a quarter's whole)")
    args = ap.parse_args(join_negative_values(sys.argv[1:]))
    fdem_io.check_dir(args.output_dir)
    xlim = parse_pair(args.xlim, "--xlim") if args.xlim else None
    ylim = parse_pair(args.ylim, "--ylim") if args.ylim else None
    times = parse_times(args.times) if args.times else None
    if args.times is not None and not times:
        fdem_io.fail("--times is empty")
    png = args.output or os.path.join(args.output_dir, "cracks.png")
    with fdem_io.FieldsFile(args.output_dir) as ff:
        dim = ff.dim
    if dim == 3:
        stats = render_3d(args.output_dir, png, args.step, args.time, times, parse_views(args.views),
                          AXES.index(args.normal) if args.normal else None,
                          AXES.index(args.section_axis) if args.section_axis else None,
                          args.section_at, xlim, ylim,
                          parse_pair(args.zlim, "--zlim") if args.zlim else None, args.scale,
                          args.color, args.edges, args.min_damage, args.cmap, args.dpi, args.title,
                          parse_mirror(args.mirror))
    else:
        if args.views != ",".join(VIEWS_3D) or args.normal or args.section_axis or \
                args.section_at is not None or args.zlim or args.mirror:
            fdem_io.fail("--views, --normal, --section-axis, --section-at, --zlim and --mirror are for 3D runs; "
                         "'%s' holds a 2D mesh" % args.output_dir)
        stats = render(args.output_dir, png, args.step, args.time, times, xlim, ylim, args.scale,
                       args.color, args.edges, args.min_damage, args.cmap, args.cols, args.dpi,
                       args.title, args.report)
    if args.report:
        for s in stats:
            print(" ".join("%s=%s" % (k, ("%.6g" % v) if isinstance(v, float) else v)
                           for k, v in s.items()))
    print("wrote %s (%d panel(s): steps %s)" % (png, len(stats), ", ".join(str(s["step"]) for s in stats)))
    return 0


if __name__ == "__main__":
    fdem_io.run_main(main)
