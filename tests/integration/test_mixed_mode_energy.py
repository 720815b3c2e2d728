#!/usr/bin/python3
"""Mixed-mode fracture energy (issue 10, A.6; docs/DECISIONS.md 5). With a shear
strength fs > 0 the joint law is path-dependent, and the program accumulates each
point's dissipation at every accepted step as the work of its tractions minus the
change of its stored energy (it used the Mode-I closed form G(D), which misses the
work done in shear, and the balance could not close).

The bar-spall bar (examples/bar-spall) with the C4 shear strength fs = 17.9 MPa:
- pulled straight apart it breaks along its ligament (1.6 mm x 1 m) as without fs
  (test_bar_spall: Gf x area within 1e-3), but the slips of the joints near the notch now
  damage them too, so it dissipates a little more (3.4%): at least Gf x area, and the
  energy balance closes within 1e-3 of the fracture energy (measured 1.4e-5; the old
  Mode-I formula: 2.4e-3);
- pulled apart while its ends are also sheared (vertical velocities -3 and +3 m/s on
  the end faces and a matching initial field), the crack opens in mixed mode, more
  than Gf per unit area is dissipated, and the energy balance closes within 1e-3 of
  the fracture energy over the whole run (measured: 6e-5; the old Mode-I formula left
  5.7% of it unaccounted for). Central differences close this balance to about
  1e-7 of the largest energy on the Mode-I bar, i.e. 1e-6 of the fracture energy:
  1e-3 leaves room for the integrator while catching any formula that misses the shear work."""
import fdemtest as T

Gf, area = 4.0, (2e-3 - 0.4e-3) * 1.0
base = ["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_bar_shear_strength", "17.9e6",
        "-fdem_output_interval", "0", "-fdem_write_fields", "0", "-fdem_progress_interval", "0", "-fdem_energy_tolerance", "0"]


def balance(h):
    return abs(h["total_energy"] - h["total_energy"][0]).max()


_, out = T.run(base)
h = T.csv(out + "/history.csv")
ratio = h["fracture_dissipated"][-1] / (Gf * area)
T.check(h["broken_joints"][-1] >= 4 and 1 <= ratio < 1.1, "pulled straight, fs > 0: %d joints broken, dissipated / (Gf x ligament area) = %.4f" % (h["broken_joints"][-1], ratio))
T.check(balance(h) < 1e-3 * h["fracture_dissipated"][-1],
        "pulled straight, fs > 0: largest balance error %.2e of the fracture energy" % (balance(h) / h["fracture_dissipated"][-1]))

_, out = T.run(base + ["-fdem_bar_initial_velocity", "-1,-3", "-fdem_bar_initial_velocity_gradient", "100,0,300,0",
                       "-fdem_left_velocity", "-1,-3", "-fdem_right_velocity", "1,3"])
h = T.csv(out + "/history.csv")
fd = h["fracture_dissipated"][-1]
T.check(h["broken_joints"][-1] > 0 and fd > 1.5 * Gf * area,
        "pulled and sheared: %d joints broken, dissipated %.3f x Gf x ligament area (mixed mode: more than Gf)" % (h["broken_joints"][-1], fd / (Gf * area)))
T.check(balance(h) < 1e-3 * fd, "pulled and sheared: largest balance error %.2e of the fracture energy %.4e J (< 1e-3)" % (balance(h) / fd, fd))
T.finish()
