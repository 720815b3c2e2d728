#!/usr/bin/python3
"""bar-spall (METHOD.md Sec. 4): the fracture energy dissipated equals Gf times
the crack area within 1%, for two meshes, two joint penalties and both (a,b,c)
softening curves. The crack area is measured: the total length of the broken
joints (times the thickness 1 m). Each broken joint also dissipates its
pre-peak energy, 2/3 ft delta_p per unit area = (4/3) h ft^2/(p Gf) of Gf,
at most 0.34% here (h <= 0.5 mm, p >= 500 E). Also: the crack is the ligament
x = 10 mm above the notch, and the energy balance closes to 1e-3."""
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
            ratio = h["fracture_dissipated"][-1] / (Gf * area)
            T.check(abs(area - 1.6e-3) < 1e-6 and np.all(abs(mid[:, 0] - 0.01) < 1e-9),
                    "%s: crack along the ligament, area %.6e m^2 (1.6e-3)" % (tag, area))
            T.check(abs(ratio - 1) < 0.01, "%s: dissipated / (Gf x area) = %.5f" % (tag, ratio))
            import h5py
            with h5py.File(out + "/fields.h5", "r") as f:
                g = f["steps"][sorted(f["steps"].keys())[-1]]
                per_joint = g["joints/dissipated"][:].sum()
            T.check(abs(per_joint / h["fracture_dissipated"][-1] - 1) < 1e-10,
                    "%s: energy dissipated per joint (fields.h5) sums to history's %.6e J" % (tag, h["fracture_dissipated"][-1]))
            scale = max(h["kinetic"].max(), h["elastic"].max())
            drift = abs(h["total_energy"][-1] - h["total_energy"][0]) / scale
            T.check(drift < 1e-3, "%s: energy balance error %.2e of the largest energy" % (tag, drift))
T.finish()
