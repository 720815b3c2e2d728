#!/usr/bin/python3
"""Time stepping through TS (METHOD.md Sec. 2):
- the critical step printed is the stability limit of central differences:
  a run at the critical step stays bounded, one 10% above it blows up (with
  -fdem_allow_unstable_dt), and without that option the step is refused;
- the standard explicit TS types run on the same problem as a first-order
  system: RK4 and SSP (rk104) give the wave speed of the central-difference
  run within 0.5% (the front itself is a step, where schemes differ in their
  dispersion), explicit Euler runs (it is unstable for undamped oscillation at
  any step: only that it runs is checked);
- velocity-dependent forces see the right velocity: with viscous damping the
  energy balance (damping_dissipated included) closes within 1% for central
  differences and RK4, and damping really dissipates;
- joint damage is committed once per accepted step: RK4 (4 stages a step)
  breaks the bar-spall bar with the same dissipated energy, Gf x area within 1%."""
import numpy as np
import fdemtest as T

base = ["-options_file", "tests/integration/bar_wave.opts", "-fdem_bar_joint_penalty", "7e12"]
p, out = T.run(base + ["-ts_max_steps", "1"])
import re
dtc = float(re.search(r"critical time step ([0-9.e+-]+) s", p.stdout).group(1))


def default_step(stdout):
    """(reported step, fraction, step the progress line shows) of a run without -ts_dt."""
    m = re.search(r"time step without -ts_dt: ([0-9.e+-]+) s, ([0-9.]+) of the critical", stdout)
    taken = re.search(r"dt ([0-9.e+-]+) s", stdout)
    return float(m.group(1)), float(m.group(2)), float(taken.group(1))


for opts, expect in [(base, 0.9), (["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_output_interval", "0"], 0.35)]:
    p, _ = T.run(opts + ["-ts_max_steps", "1", "-fdem_progress_interval", "1"])
    reported, fraction, taken = default_step(p.stdout)
    dtc_case = float(re.search(r"critical time step ([0-9.e+-]+) s", p.stdout).group(1))
    T.check(fraction == expect and abs(reported / (expect * dtc_case) - 1) < 1e-6 and abs(taken / reported - 1) < 1e-3,
            "%s: default step %.4e s = %.2f x critical (expected %.2f), taken %.4e s" % (opts[1], reported, fraction, expect, taken))


def wave_speed(d):
    t = d["time"]

    def arrival(v, half=0.05):
        j = int(np.argmax(v >= half))
        return t[j - 1] + (t[j] - t[j - 1]) * (half - v[j - 1]) / (v[j] - v[j - 1])
    return 0.04 / (arrival(d["b_vx"]) - arrival(d["a_vx"]))

_, out = T.run(base + ["-ts_dt", repr(dtc), "-ts_max_steps", "4000", "-ts_max_time", "1"])
h = T.csv(out + "/history.csv")
bal = abs(h["total_energy"] - h["total_energy"][0]).max() / h["external_work"][-1]
T.check(np.all(np.isfinite(h["total_energy"])) and bal < 0.01, "dt = critical (%.6e s): bounded, energy balance error %.2e of the work done" % (dtc, bal))
_, out = T.run(base + ["-ts_dt", repr(1.1 * dtc), "-ts_max_steps", "4000", "-ts_max_time", "1", "-fdem_allow_unstable_dt", "-fdem_energy_tolerance", "0"])
h = T.csv(out + "/history.csv")
e = h["kinetic"] + h["elastic"] + h["joint_elastic"]
T.check(not np.all(np.isfinite(e)) or e[-1] > 1e3 * max(abs(h["external_work"]).max(), 1e-30),
        "dt = 1.1 x critical: unstable, as the estimate says")
# The energy-balance check (-fdem_energy_tolerance, default 0.5) stops that run early, saying where.
p, out = T.run(base + ["-ts_dt", repr(1.1 * dtc), "-ts_max_steps", "4000", "-ts_max_time", "1", "-fdem_allow_unstable_dt"], expect_ok=False)
h = T.csv(out + "/history.csv")
stopped = re.search(r"Energy balance broken at step (\d+)", p.stdout + p.stderr)
T.check(p.returncode != 0 and stopped is not None and int(stopped.group(1)) == int(h["step"][-1]) and int(stopped.group(1)) < 4000
        and abs(h["total_energy"][-1] - h["total_energy"][0]) > 0.5 * max(h["kinetic"].max(), abs(h["total_energy"][0])),
        "dt = 1.1 x critical without -fdem_energy_tolerance 0: stopped by the energy check at step %s (history up to it kept)" % (stopped.group(1) if stopped else "-"))
p, _ = T.run(base + ["-ts_dt", repr(1.1 * dtc)], expect_ok=False)
T.check(p.returncode != 0 and "-fdem_allow_unstable_dt" in p.stdout + p.stderr, "dt = 1.1 x critical refused without -fdem_allow_unstable_dt")

c_ref = None
for ts in [["-ts_type", "fdemcd"], ["-ts_type", "rk", "-ts_rk_type", "4"], ["-ts_type", "ssp", "-ts_ssp_type", "rk104"], ["-ts_type", "euler", "-fdem_energy_tolerance", "0"]]:  # euler gains energy: the blow-up check is off
    _, out = T.run(base + ts + ["-ts_dt", repr(0.5 * dtc), "-ts_max_time", "1.6e-5"])
    d = T.csv(out + "/probes.csv")
    if ts[1] == "euler":
        T.check(len(d) == n_rows, "euler runs the problem to the end (%d rows)" % len(d))
        continue
    c = wave_speed(d)
    if c_ref is None:
        c_ref, n_rows = c, len(d)
        continue
    T.check(abs(c / c_ref - 1) < 0.005, "%s: wave speed %.1f m/s, %+.3f%% from central differences" % (" ".join(ts), c, 100 * (c / c_ref - 1)))

for ts in [["-ts_type", "fdemcd"], ["-ts_type", "rk", "-ts_rk_type", "4"]]:
    _, out = T.run(base + ts + ["-fdem_bar_viscosity", "5000", "-ts_max_time", "1.6e-5"])
    h = T.csv(out + "/history.csv")
    bal = abs(h["total_energy"][-1] - h["total_energy"][0]) / h["external_work"][-1]
    T.check(h["damping_dissipated"][-1] > 0.01 * h["external_work"][-1] and bal < 0.01,
            "%s with viscosity: damping dissipates %.3g of the work, balance error %.2e" % (ts[1], h["damping_dissipated"][-1] / h["external_work"][-1], bal))

_, out = T.run(["-options_file", "examples/bar-spall/bar-spall.opts", "-ts_type", "rk", "-ts_rk_type", "4",
                "-fdem_output_interval", "0", "-fdem_progress_interval", "0", "-fdem_dt_fraction", "0.5"])
h = T.csv(out + "/history.csv")
seg, dmg = T.last_step_joints(out)
area = np.linalg.norm(seg[dmg >= 1][:, 1] - seg[dmg >= 1][:, 0], axis=1).sum()
ratio = h["fracture_dissipated"][-1] / (4.0 * area) if area > 0 else 0
T.check(abs(ratio - 1) < 0.01, "RK4 bar-spall: dissipated / (Gf x area) = %.5f" % ratio)
T.finish()
