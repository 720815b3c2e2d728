#!/usr/bin/python3
"""Gravity (METHOD.md Sec. 6): two free steel discs released from rest under
g = (0, -9.81) m/s^2 fall together: every node moves by -g t^2/2 (central
differences integrate a constant acceleration exactly; the tolerance is the
round-off self-stress of the reference state against m g, < 1e-6), and the
work of gravity, counted in external_work, equals the kinetic energy."""
import fdemtest as T

_, out = T.run(["-options_file", "tests/integration/two_discs.opts", "-fdem_disc_left_initial_velocity", "0,0",
                "-fdem_gravity", "0,-9.81", "-ts_max_time", "2e-4", "-fdem_write_fields", "0"])
p = T.csv(out + "/probes.csv")
h = T.csv(out + "/history.csv")
t = p["time"][-1]
for n in ["L", "R"]:
    T.check(abs(p[n + "_uy"][-1] / (-0.5 * 9.81 * t * t) - 1) < 1e-6 and abs(p[n + "_ux"][-1]) < 1e-12,
            "disc %s falls by %.6e m (g t^2/2 = %.6e m)" % (n, -p[n + "_uy"][-1], 0.5 * 9.81 * t * t))
T.check(abs(h["external_work"][-1] / h["kinetic"][-1] - 1) < 1e-6,
        "work of gravity %.6e J = kinetic energy %.6e J" % (h["external_work"][-1], h["kinetic"][-1]))
T.finish()
