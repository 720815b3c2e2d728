#!/usr/bin/python3
"""bar-spall (METHOD.md Sec. 4): a bar pulled apart dissipates Gf per unit crack
area whatever the mesh, the joint penalty and the (a,b,c) softening curve. The
crack area comes from the geometry (bar-spall.geo): the ligament above the notch,
H - a = 2 mm - 0.4 mm = 1.6 mm, times the thickness 1 m. The fracture energy in
history.csv must be Gf x 1.6e-3 m^2 within 1e-3, for two meshes, two joint
penalties and both curves. What a broken joint dissipates beyond Gf is only the
elastic shear energy 1/2 (p/h) s^2 it lets go (decision 16; the bar is pulled
straight, so the slips are small) plus whatever its cracked but unbroken
neighbours dissipate (none here: the crack is one line of joints); the old
dissipation, Gf + 2/3 ft delta_p, was 0.17-0.34% high (1.0017 on the coarse mesh
at 1000 E), so 1e-3 tells the two apart. The crack must also lie on the ligament
(the broken joints' midpoints at x = 10 mm, their lengths summing to 1.6 mm), and
the energy balance close to 1e-3 of the largest energy: the fracture energy is
about 15% of it, so an error in the dissipation would show there too."""
import numpy as np
import fdemtest as T

Gf, ft, E = 4.0, 30e6, 70e9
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
            seg, dmg = T.last_step_joints(out)
            broken = seg[dmg >= 1.0]
            area = np.linalg.norm(broken[:, 1] - broken[:, 0], axis=1).sum() * 1.0
            mid = broken.mean(axis=1)
            ratio = h["fracture_dissipated"][-1] / (Gf * (2e-3 - 0.4e-3) * 1.0)
            T.check(abs(area - 1.6e-3) < 1e-6 and np.all(abs(mid[:, 0] - 0.01) < 1e-9),
                    "%s: crack along the ligament, area %.6e m^2 (1.6e-3)" % (tag, area))
            T.check(abs(ratio - 1) < 1e-3, "%s: dissipated / (Gf x ligament area) = %.6f" % (tag, ratio))
            scale = max(h["kinetic"].max(), h["elastic"].max())
            drift = abs(h["total_energy"][-1] - h["total_energy"][0]) / scale
            T.check(drift < 1e-3, "%s: energy balance error %.2e of the largest energy" % (tag, drift))
T.finish()
