#!/usr/bin/python3
"""A short C6 (issue 13's acceptance; examples/plate-bullet/plate-bullet.opts,
the paper's mesh: 4,354 tetrahedra of about 4 mm in the plate, one through its
4 mm, 7,244 triangular joints, 5 ns): the clamped circular glass plate struck
at its centre by the steel bullet at 1.98 m/s, the gap closed to 1 um, run to
50 us of contact. Checked on the per-cell damage of fields.h5 (a cell's largest
joint damage) and the bullet's nodes:
- damage starts at the centre: at the first output with damage (12.5 or
  25 us), every damaged glass cell lies within 5 mm of the axis (the bullet's
  contact zone; measured at 25 us: 6 cells within 2.1 mm);
- no joint point broken (D = 1) within 10 mm of the rim (r > 40 mm) by 50 us
  (the issue's "no broken joint within 10 mm of the rim"; measured: the
  farthest cell with a broken point at r = 23 mm at 50 us; later the clamped rim
  itself does get damaged: cells with broken points at r = 47.6 mm by 75 us);
- the bullet slows: its mean vertical velocity from -1.98 m/s to above -1.9
  m/s at 50 us (measured -1.55 m/s), and it keeps moving down (below 0);
- the energy balance closes within 1e-3 of the impact energy.
Cost: 10,000 steps of 5,128 tetrahedra, 47 s on the loaded machine.
Pictures (python-tools/render_cracks.py, issue 13 item 6) of the same run, three
times by three views (from the impact side, from the back, the section y = 0):
- its --report counts of broken (every point, decision 28), damaged (the others with
  D > 0) and opened (those of them with a broken point) joint triangles per panel
  equal those of joints/point_damage read here, and both plan views draw them all;
  the broken count equals history.csv's broken_joints at the step, and a joint's
  damage is its largest point's;
- the section's joint segments lie on the plane y = 0 (within 1e-12 m) and are as many
  as the damaged joint triangles (reference + displacement, read here) with corners on
  both sides of it; some glass and bullet cells are cut;
- the PNG is written and not blank (test_tools.check_png).
Measured at 25, 37.5, 50 us: 0/4, 0/30, 0/41 broken/damaged joint triangles (3, 25, 35
of them opened at a point); 3, 4, 5 section segments (none broken) over 407, 400, 404
cut cells, on the plane; the three-by-three figure costs 2 s.
--mirror (examples/plate-bullet-fine's quarter drawn whole): reflected in x = 0 the
counts stay the model's and every drawn joint, segment and cut cell is drawn twice."""
import os
import subprocess
import sys
import h5py
import numpy as np
import fdemtest as T

_, out = T.run(["-options_file", "examples/plate-bullet/plate-bullet.opts", "-fdem_mesh_parameters", "gap=1e-6", "-ts_max_time", "5e-5",
                "-fdem_output_times", "1.25e-5,2.5e-5,3.75e-5,5e-5", "-fdem_history_interval", "100", "-fdem_progress_interval", "0"])
h = T.csv(out + "/history.csv")
with h5py.File(out + "/fields.h5", "r") as f:
    X = f["mesh/reference"][:].reshape(-1, 4, 3)
    region = f["mesh/region"][:].ravel()
    steps = sorted(f["steps"].keys())
    damage = [f["steps"][s]["damage"][:].ravel() for s in steps]
    vz = [f["steps"][s]["velocity"][:].reshape(-1, 4, 3)[region == 1, :, 2].mean() for s in steps]
c = X.mean(axis=1)
r = np.hypot(c[:, 0], c[:, 1])
glass = region == 0
first = next((i for i, D in enumerate(damage) if (D[glass] > 0).any()), None)
T.check(first is not None, "the plate is damaged by 50 us")
if first is not None:
    d = glass & (damage[first] > 0)
    T.check(r[d].max() < 5e-3, "damage starts at the centre: at output %d (step %s) %d damaged cells, all within %.2f mm of the axis" % (first, steps[first], d.sum(), 1e3 * r[d].max()))
near_rim = [(glass & (D >= 1) & (r > 0.04)).sum() for D in damage]
broken = glass & (damage[-1] >= 1)
T.check(max(near_rim) == 0, "no joint point broken within 10 mm of the rim (farthest cell with a broken point at r = %.1f mm at 50 us)" % (1e3 * r[broken].max() if broken.any() else 0))
T.check(-1.9 < vz[-1] < 0, "the bullet slows: mean vertical velocity %.3f -> %.3f m/s" % (vz[0], vz[-1]))
bal = abs(h["total_energy"] - h["total_energy"][0]).max() / h["kinetic"][0]
T.check(bal < 1e-3, "energy balance error %.2e of the impact energy" % bal)

# ---- pictures of the crack pattern (render_cracks.py on a 3D run)
sys.path.insert(0, os.path.join(T.ROOT, "python-tools"))
import test_tools  # noqa: E402  (its PNG check and --report parser)

png = os.path.join(out, "cracks3d.png")
p = subprocess.run(["/usr/bin/python3", os.path.join(T.ROOT, "python-tools", "render_cracks.py"), out,
                    "--times", "2.5e-5,3.75e-5,5e-5", "--views", "top,bottom,section", "--section-axis", "y",
                    "--section-at", "0", "--report", "-o", png], capture_output=True, text=True, timeout=300)
T.check(p.returncode == 0, "render_cracks.py on the 3D run (exit %d) %s" % (p.returncode, p.stderr.strip()[-500:]))
rep = test_tools.parse_report(p.stdout)
T.check(len(rep) == 3, "render_cracks: 3 panels reported (%d)" % len(rep))
with h5py.File(out + "/fields.h5", "r") as f:
    by_step = {int(np.ravel(f["steps"][s].attrs["step"])[0]): s for s in f["steps"]}
    for r in rep:
        g = f["steps"][by_step[r["step"]]]
        if "joints" in g:
            D = g["joints/damage"][:].ravel()
            P = g["joints/point_damage"][:].reshape(-1, 3)
            y = (g["joints/reference"][:] + g["joints/displacement"][:]).reshape(-1, 3, 3)[:, :, 1]
        else:
            D, P, y = np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3))
        # decision 28 from the points: broken at all three, opened at one or two
        all_pts, any_pt = (P >= 1).all(axis=1), (P >= 1).any(axis=1)
        broken, opened, damaged = int(all_pts.sum()), int((any_pt & ~all_pts).sum()), int(((D > 0) & ~all_pts).sum())
        T.check(np.array_equal(D, P.max(axis=1)), "step %d: a joint's damage is its largest point's" % r["step"])
        hb = h["broken_joints"][h["step"] == r["step"]]
        T.check(len(hb) == 1 and hb[0] == broken, "step %d: joints broken at every point (%d) = history.csv's broken_joints (%s)" % (r["step"], broken, hb))
        cut = int(((y < 0).any(axis=1) & (y >= 0).any(axis=1) & (D > 0)).sum())
        T.check(r["broken"] == broken and r["damaged"] == damaged and r["opened"] == opened and
                r["top_drawn"] == r["bottom_drawn"] == broken + damaged,
                "pictures at step %d: %d broken, %d damaged (%d of them opened at a point) joint triangles reported and "
                "drawn from both sides (fields.h5: %d, %d, %d)" % (r["step"], r["broken"], r["damaged"], r["opened"], broken, damaged, opened))
        T.check(r["section_joints"] == cut and r["section_max_offset"] < 1e-12 and r["section_cells"] > 0,
                "section y = 0 at step %d: %d joint segments (%d triangles cross it), %d of them broken, off the "
                "plane by %.1e m, %d cells cut" % (r["step"], r["section_joints"], cut, r["section_broken"],
                                                  r["section_max_offset"], r["section_cells"]))
T.check(test_tools.check_png("3D crack pictures", png, min_px=600), "the PNG %s is written, not blank" % png)

# ---- --mirror (examples/plate-bullet-fine's quarter drawn whole): reflected in x = 0,
# the whole plate lies on itself; the counts stay the model's, every drawn joint and cut
# cell is drawn twice, and the section y = 0 (which the reflection maps to itself) is
# still on the plane.
png2 = os.path.join(out, "cracks3d-mirror.png")
p = subprocess.run(["/usr/bin/python3", os.path.join(T.ROOT, "python-tools", "render_cracks.py"), out,
                    "--times", "2.5e-5,3.75e-5,5e-5", "--views", "top,bottom,section", "--section-axis", "y",
                    "--section-at", "0", "--mirror", "x", "--report", "-o", png2], capture_output=True, text=True, timeout=300)
T.check(p.returncode == 0, "render_cracks.py --mirror x (exit %d) %s" % (p.returncode, p.stderr.strip()[-500:]))
rep2 = test_tools.parse_report(p.stdout)
T.check(len(rep2) == len(rep), "--mirror: %d panels reported" % len(rep2))
for r, m in zip(rep, rep2):
    same = all(m[k] == r[k] for k in ("step", "cells", "joints", "broken", "damaged", "opened"))
    twice = all(m[k] == 2 * r[k] for k in ("top_drawn", "bottom_drawn", "top_drawn_broken", "section_joints", "section_broken", "section_cells"))
    T.check(same and twice and m["section_max_offset"] < 1e-12,
            "--mirror x at step %d: the model's counts (%d broken, %d damaged), twice the drawn ones (%d joints from the top, "
            "%d section segments, %d cut cells)" % (m["step"], m["broken"], m["damaged"], m["top_drawn"], m["section_joints"], m["section_cells"]))
# The counts above cannot tell a reflection from a copy; the geometry can. Reflected in
# z = 0 (the plate's top face), every node's copy is at (x, y, -z), and the faces on
# z = 0 meet their reflections: the reflected mesh's boundary faces are twice the
# model's less the two copies of each glass top face (the bullet, 1 um above, keeps
# all of its faces).
import render_cracks  # noqa: E402
with render_cracks.fdem_io.FieldsFile(out) as ff:
    mesh = ff.mesh_3d()
ref = mesh["reference"]
faces, _ = render_cracks.boundary_faces(mesh["cells"], ref)
on_top = int((ref[faces][:, :, 2] == 0).all(axis=1).sum())
mm = render_cracks.mirror_mesh(mesh, (2,))
faces_m, _ = render_cracks.boundary_faces(mm["cells"], mm["reference"])
T.check(np.array_equal(mm["reference"][len(ref):], ref * [1, 1, -1]) and len(mm["cells"]) == 2 * len(mesh["cells"])
        and on_top > 0 and len(faces_m) == 2 * len(faces) - 2 * on_top,
        "mirror_mesh in z = 0: nodes reflected, %d boundary faces = 2 x %d - 2 x %d on the plane"
        % (len(faces_m), len(faces), on_top))
p = subprocess.run(["/usr/bin/python3", os.path.join(T.ROOT, "python-tools", "render_cracks.py"), out, "--mirror", "x,w"],
                   capture_output=True, text=True, timeout=300)
T.check(p.returncode != 0 and "--mirror 'x,w'" in p.stderr, "--mirror x,w is refused, naming the option (%s)" % p.stderr.strip()[-200:])
T.finish()
