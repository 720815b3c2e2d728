#!/usr/bin/python3
"""Undamped elastic vibration: a free glass bar (bar-spall mesh, elastic
joints, no fracture) set stretching by v = 100 1/s (x - 10 mm) vibrates
axially (period 2L/c = 7.6 us). Over 10^4 central-difference steps at the
default step (0.9 of the critical one, several periods) the total energy
changes by less than 0.1%: central differences conserve a modified energy, so
the printed one only oscillates, by O((omega dt)^2) of the highest modes."""
import fdemtest as T

_, out = T.run(["-fdem_mesh", "examples/bar-spall/bar-spall.geo", "-fdem_bar_density", "2500",
                "-fdem_bar_youngs_modulus", "70e9", "-fdem_bar_poisson_ratio", "0.2",
                "-fdem_bar_initial_velocity", "-1,0", "-fdem_bar_initial_velocity_gradient", "100,0,0,0",
                "-ts_max_steps", "10000", "-ts_max_time", "1", "-fdem_history_interval", "10",
                "-fdem_write_fields", "0", "-fdem_progress_interval", "0"])
h = T.csv(out + "/history.csv")
T.check(int(h["step"][-1]) == 10000, "ran 10^4 steps (to t = %.3g s)" % h["time"][-1])
e = h["total_energy"]
drift = abs(e - e[0]).max() / e[0]
T.check(drift < 1e-3, "largest total-energy change %.2e of the initial energy" % drift)
k = h["kinetic"]
T.check(k.min() < 0.05 * k[0] and (k[-200:].max() > 0.5 * k[0]),
        "the bar vibrates: kinetic energy goes down to %.3f and back up to %.3f of its start" % (k.min() / k[0], k[-200:].max() / k[0]))
T.finish()
