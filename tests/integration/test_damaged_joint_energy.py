#!/usr/bin/python3
"""Damaged joints do not create energy at the program's default step (issue 10, A.3;
docs/DECISIONS.md 3 and 17). A 10 mm plate of four triangles, clamped on its left edge
and moving at 1 m/s, rings for 36 ms; two joints get damaged, none breaks.

A damaged point used to press on the penalty 2 ft/delta_p but open on the slope
2 z(D) ft/delta_e: a kink at zero opening, which central differences cross with an
error of order (omega dt)^3 of the ringing energy at every crossing, and the damage
ratchets the gain up. At 0.45 of the critical step the balance grew to +0.47 of the
initial energy and the joints "dissipated" 27 times the converged energy.

Checks:
- at the default step the total energy stays within 1e-2 of the initial (kinetic)
  energy over the whole run (the elastic integrator's own bounded oscillation on this
  stiff little mesh is 0.6% at 0.35 of the critical step, measured with unbreakable joints);
- the fracture energy is within 15% of the converged one, 1.67014e-3 J (the 0.02
  step: 50 s, too slow for the suite). The stored value is checked here against a run
  at 0.1 (10 s): central differences are second order, and 0.1 and 0.02 differ by
  0.8%, so 0.02 is within 0.8%/24 = 0.03% of the limit; the 0.1 run must agree with
  the stored value within 1.5% (else the law changed and the value is stale);
- a joint too long for its penalty (pre-peak energy above Gf) is refused with a
  sentence that names the option to change."""
import fdemtest as T

FRACTURE_CONVERGED = 1.67014e-3           # J, -fdem_dt_fraction 0.02
opts = ["-options_file", "tests/integration/tiny_plate.opts"]


def run(extra):
    p, out = T.run(opts + extra)
    h = T.csv(out + "/history.csv")
    return p, h


p, h = run([])
E0 = h["total_energy"][0]  # the initial kinetic energy (the clamped nodes' share of the mass is at rest)
T.check(abs(h["kinetic"][0] / E0 - 1) < 1e-15, "initial energy %.6e J is all kinetic" % E0)
err = abs(h["total_energy"] - E0).max() / E0
fracture = h["fracture_dissipated"][-1]
T.check(h["damaged_joints"][-1] == 2 and h["broken_joints"][-1] == 0, "two joints damaged, none broken")
T.check(err < 1e-2, "default step: largest energy balance error %.2e of the initial energy (< 1e-2)" % err)
T.check(abs(fracture / FRACTURE_CONVERGED - 1) < 0.15,
        "default step: fracture energy %.5e J, %.3f of the converged %.5e J (within 15%%)" % (fracture, fracture / FRACTURE_CONVERGED, FRACTURE_CONVERGED))

_, h1 = run(["-fdem_dt_fraction", "0.1", "-fdem_history_interval", "500"])
f1 = h1["fracture_dissipated"][-1]
T.check(abs(f1 / FRACTURE_CONVERGED - 1) < 0.015, "0.1 of the critical step: fracture energy %.5e J, %.4f of the stored converged value" % (f1, f1 / FRACTURE_CONVERGED))

# Joints of 7.07 mm with p = 7e11 Pa: largest joint 3 p Gf/(4 ft^2) = 2.33 mm.
p, _ = T.run(opts + ["-fdem_plate_joint_penalty", "7e11", "-ts_max_steps", "1"], expect_ok=False)
T.check(p.returncode != 0 and "-fdem_plate_joint_penalty" in p.stdout + p.stderr,
        "a joint longer than 3 p Gf/(4 ft^2) is refused, naming -fdem_plate_joint_penalty (exit %d)" % p.returncode)
T.finish()
