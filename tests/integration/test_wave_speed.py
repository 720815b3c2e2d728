#!/usr/bin/python3
"""Longitudinal wave speed in a glass bar within 1% of the closed form
(CASES.md): free long faces, c = sqrt(E/rho) = 5291.5 m/s; long faces held in
y (no lateral strain, plane stress): c = sqrt(E/(rho (1-nu^2))) = 5400.6 m/s.
The front's half-height point is timed at two probes 40 mm apart. FEM-DEM
joints add a compliance ~E/p: with p = 1000 E it is 0.1-0.2% of the speed."""
import math
import numpy as np
import fdemtest as T

E, rho, nu = 70e9, 2500.0, 0.2
refs = {"": math.sqrt(E / rho), "-fdem_fix_y top,bottom": math.sqrt(E / (rho * (1 - nu * nu)))}
for disc in ["fem", "fdem"]:
    for bc, c_ref in refs.items():
        _, out = T.run(["-options_file", "tests/integration/bar_wave.opts", "-fdem_bar_discretisation", disc,
                        "-fdem_bar_joint_penalty", "7e13"] + bc.split())
        d = T.csv(out + "/probes.csv")
        t = d["time"]

        def arrival(v, half=0.05):
            j = int(np.argmax(v >= half))
            return t[j - 1] + (t[j] - t[j - 1]) * (half - v[j - 1]) / (v[j] - v[j - 1])

        c = 0.04 / (arrival(d["b_vx"]) - arrival(d["a_vx"]))
        T.check(abs(c / c_ref - 1) < 0.01, "%s %s: wave speed %.1f m/s vs %.1f m/s (%+.2f%%)" % (disc, bc or "free faces", c, c_ref, 100 * (c / c_ref - 1)))
T.finish()
