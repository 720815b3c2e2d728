#!/usr/bin/python3
"""bar-spall (METHOD.md Sec. 4): a bar pulled apart dissipates Gf per unit crack
area whatever the mesh, the joint penalty and the (a,b,c) softening curve. The
crack area comes from the geometry (bar-spall.geo): the ligament above the notch,
H - a = 2 mm - 0.4 mm = 1.6 mm, times the thickness 1 m.
- The joints that broke (fields.h5) dissipated Gf x 1.6e-3 m^2 within 5e-4: beyond
  Gf a broken joint only lets go the elastic shear energy 1/2 (p/h) s^2 it held
  (decision 16; the bar is pulled straight: measured <= 6e-5). The old law
  dissipated Gf + 2/3 ft delta_p, 1.1e-3 to 3.4e-3 too much here.
- The fracture energy of history.csv, which also holds what the cracked but unbroken
  joints beside the crack dissipated (a process zone: none on the coarse mesh, 4
  joints with D < 0.03 and 0.18% on the fine one), lies between Gf x area and
  1.003 x Gf x area.
- The crack lies on the ligament (the broken joints' midpoints at x = 10 mm, their
  lengths summing to 1.6 mm), and the energy balance closes to 1e-3 of the largest
  energy.
- In 3D (the slot-notched bar of tests/integration/meshes/bar-spall-3d.geo, tetrahedra,
  triangular joints at p = 1000 E): the broken joints' triangles tile the ligament
  (1.6 mm x 1 mm, reference areas summed) in the plane x = 10 mm and dissipated Gf x area
  within 5e-4 (measured 7e-6); history's fracture energy, with the damaged faces
  around the crack (a wider process zone than in 2D: damaged unbroken joints beside
  the ligament, measured 0.70%), between Gf x area and 1.01 Gf x area; the balance within 1e-3;
  fields.h5's joints/broken is decision 28's rule read from joints/point_damage (all three
  points broken) and its count is history.csv's broken_joints at the last step (26)."""
import numpy as np
import fdemtest as T

Gf, ft, E = 4.0, 30e6, 70e9


def check_energies(tag, h, dmg, dis, GfA, process_zone):
    """The broken joints (fields.h5's damage 1) dissipated Gf x area within 5e-4; history's fracture
    energy, process zone included, between Gf x area and process_zone times it; the balance within 1e-3."""
    ratio_broken = dis[dmg >= 1.0].sum() / GfA
    T.check(abs(ratio_broken - 1) < 5e-4, "%s: broken joints dissipated / (Gf x ligament area) = %.6f" % (tag, ratio_broken))
    ratio = h["fracture_dissipated"][-1] / GfA
    T.check(1 - 1e-9 < ratio < process_zone, "%s: fracture energy in history / (Gf x ligament area) = %.6f (process zone included)" % (tag, ratio))
    scale = max(h["kinetic"].max(), h["elastic"].max())
    drift = abs(h["total_energy"][-1] - h["total_energy"][0]) / scale
    T.check(drift < 1e-3, "%s: energy balance error %.2e of the largest energy" % (tag, drift))

for mesh in ["bar-spall", "bar-spall-fine"]:
    for p in [7e13, 3.5e13]:
        for abc in [(1.2, 1.0, 1.0), (0.63, 1.8, 6.0)]:
            tag = "%s p=%gE (a,b,c)=%s" % (mesh, p / E, abc)
            _, out = T.run(["-options_file", "examples/bar-spall/bar-spall.opts",
                            "-fdem_mesh", "examples/bar-spall/%s.geo" % mesh,
                            "-fdem_bar_joint_penalty", str(p), "-fdem_softening_a", str(abc[0]),
                            "-fdem_softening_b", str(abc[1]), "-fdem_softening_c", str(abc[2]),
                            "-fdem_output_interval", "0", "-fdem_progress_interval", "0"])
            h = T.csv(out + "/history.csv")
            import h5py
            with h5py.File(out + "/fields.h5", "r") as f:
                g = f["steps"][sorted(f["steps"].keys())[-1]]["joints"]
                seg, dmg, dis = g["coordinates"][:].reshape(-1, 2, 2), g["damage"][:].ravel(), g["dissipated"][:].ravel()
            broken = seg[dmg >= 1.0]
            length = np.linalg.norm(broken[:, 1] - broken[:, 0], axis=1).sum()
            mid = broken.mean(axis=1)
            GfA = Gf * (2e-3 - 0.4e-3) * 1.0
            T.check(abs(length - 1.6e-3) < 1e-6 and np.all(abs(mid[:, 0] - 0.01) < 1e-9),
                    "%s: crack along the ligament, length %.6e m (1.6e-3)" % (tag, length))
            check_energies(tag, h, dmg, dis, GfA, 1.003)

tag = "3D bar-spall p=1000E"
_, out = T.run(T.BAR_SPALL_3D + ["-fdem_output_interval", "0", "-fdem_progress_interval", "0"])
h = T.csv(out + "/history.csv")
import h5py
with h5py.File(out + "/fields.h5", "r") as f:
    g = f["steps"][sorted(f["steps"].keys())[-1]]["joints"]
    tri, dmg, dis = g["reference"][:].reshape(-1, 3, 3), g["damage"][:].ravel(), g["dissipated"][:].ravel()
    flag, points = g["broken"][:].ravel() > 0.5, g["point_damage"][:].reshape(-1, 3)
    last_step = int(np.ravel(f["steps"][sorted(f["steps"].keys())[-1]].attrs["step"])[0])
# decision 28 from the points: a triangle is broken when its three points are
every_point = (points >= 1.0).all(axis=1)
hb = h["broken_joints"][h["step"] == last_step]
T.check(np.array_equal(flag, every_point) and np.array_equal(dmg, points.max(axis=1)) and len(hb) == 1 and hb[0] == every_point.sum() > 0,
        "%s: joints/broken = all three points broken (%d triangles) = history.csv's broken_joints at step %d (%s); damage = largest point's"
        % (tag, every_point.sum(), last_step, hb))
broken = tri[dmg >= 1.0]
area = 0.5 * np.linalg.norm(np.cross(broken[:, 1] - broken[:, 0], broken[:, 2] - broken[:, 0]), axis=1).sum()
GfA = Gf * T.BAR_SPALL_3D_CRACK_AREA
T.check(abs(area / T.BAR_SPALL_3D_CRACK_AREA - 1) < 1e-9 and np.all(abs(broken[:, :, 0] - 0.01) < 1e-9),
        "%s: %d broken triangles in the plane x = 10 mm, area %.9e m^2 (%.1e)" % (tag, len(broken), area, T.BAR_SPALL_3D_CRACK_AREA))
check_energies(tag, h, dmg, dis, GfA, 1.01)
T.finish()
