#!/usr/bin/python3
"""Hertz impact check of a run of examples/hertz-sphere (issue 13; CASES.md,
"Closed-form checks"): contact time and peak force of the run against Hertz's
quasi-static impact of a sphere (radius R, mass m, speed V) on a half-space,

    T = 2.868 (m^2 / (R E*^2 V))^(1/5),  F = (4/3) E* sqrt(R) w^(3/2),
    w = (15 m V^2 / (16 E* sqrt(R)))^(2/5),  1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2,

and the whole force history against Hertz's equation of motion
m w'' = -(4/3) E* sqrt(R) w^(3/2), integrated here (RK45, tight tolerances) as
an independent check of the closed form. m comes from the run's own initial
kinetic energy (2 KE / V^2: the mesh's faceted sphere), times --symmetry
(4 for the quarter model: its forces and energies are a quarter of the
whole's). The force is history.csv's pair-force column along z
(`force_<a>_on_<b>_z`, the first one), times --symmetry.

    /usr/bin/python3 hertz_check.py OUTPUT_DIR --speed V [--symmetry 4] [-o PNG]

Prints T, F, their errors and the energy balance; writes a figure of F(t)
(run and Hertz) when -o is given. Exit status 0 whatever the errors: a
report, not a test (tests/integration/test_hertz_sphere.py is the test).
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fdem_io  # noqa: E402


def effective_modulus(E1, nu1, E2, nu2):
    return 1.0 / ((1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2)


def hertz_closed_form(m, R, Es, V):
    """Contact time, peak force and peak approach of Hertz's impact."""
    T = 2.868 * (m ** 2 / (R * Es ** 2 * V)) ** 0.2
    w = (15 * m * V ** 2 / (16 * Es * np.sqrt(R))) ** 0.4
    return T, 4.0 / 3.0 * Es * np.sqrt(R) * w ** 1.5, w


def hertz_force_history(m, R, Es, V, n=400):
    """Times and forces of m w'' = -k w^1.5 from w = 0, w' = V until w returns to 0."""
    from scipy.integrate import solve_ivp
    k = 4.0 / 3.0 * Es * np.sqrt(R)
    T, _, _ = hertz_closed_form(m, R, Es, V)

    def rhs(t, y):
        return [y[1], -k / m * max(y[0], 0.0) ** 1.5]

    def left(t, y):
        return y[0]
    left.terminal, left.direction = True, -1
    s = solve_ivp(rhs, (0, 2 * T), [0.0, V], rtol=1e-10, atol=1e-16, events=left,
                  dense_output=True, max_step=T / 200)
    t = np.linspace(0, s.t_events[0][0], n)
    w = np.maximum(s.sol(t)[0], 0.0)
    return t, k * w ** 1.5


def main():
    ap = fdem_io.argument_parser(__doc__)
    ap.add_argument("outdir", help="the run's output directory (history.csv)")
    ap.add_argument("--speed", type=float, required=True, help="impact speed V (m/s)")
    ap.add_argument("--radius", type=float, default=0.025, help="sphere radius R (m; default 0.025)")
    ap.add_argument("--sphere", default="200e9,0.3", help="E,nu of the sphere (default 200e9,0.3)")
    ap.add_argument("--block", default="70e9,0.2", help="E,nu of the block (default 70e9,0.2)")
    ap.add_argument("--symmetry", type=float, default=1.0, help="whole model / modelled part (4: quarter)")
    ap.add_argument("-o", "--png", help="figure of the force history")
    args = ap.parse_args()
    h = fdem_io.read_history(args.outdir)
    E1, n1 = (float(x) for x in args.sphere.split(","))
    E2, n2 = (float(x) for x in args.block.split(","))
    Es = effective_modulus(E1, n1, E2, n2)
    V, R, s = args.speed, args.radius, args.symmetry
    m = s * 2 * h["kinetic"][0] / V ** 2
    Th, Fh, w = hertz_closed_form(m, R, Es, V)
    cols = [c for c in h.columns if c.startswith("force_") and c.endswith("_z")]
    if not cols:
        raise fdem_io.FdemIOError("%s: history.csv has no force_<a>_on_<b>_z column (a 3D run with contact?)" % args.outdir)
    F = s * np.abs(h[cols[0]])
    on = np.nonzero(F > 0)[0]
    if len(on) == 0 or on[-1] == len(F) - 1:
        raise fdem_io.FdemIOError("%s: the sphere %s" % (args.outdir, "never touched" if len(on) == 0 else "had not left the block at the end"))
    t = h["time"]
    Tc = t[on[-1]] - t[on[0]]
    tr, Fr = hertz_force_history(m, R, Es, V)
    bal = np.max(np.abs(h["total_energy"] - h["total_energy"][0])) / h["kinetic"][0]
    print("m = %.5f kg (from the initial kinetic energy), E* = %.3f GPa, w = %.2f um, contact radius %.3f mm"
          % (m, Es / 1e9, 1e6 * w, 1e3 * np.sqrt(R * w)))
    print("contact time %.2f us, Hertz %.2f us (%+.2f%%; the integrated equation of motion: %.2f us)"
          % (1e6 * Tc, 1e6 * Th, 100 * (Tc / Th - 1), 1e6 * tr[-1]))
    print("peak force %.4f kN, Hertz %.4f kN (%+.2f%%; integrated: %.4f kN)"
          % (F.max() / 1e3, Fh / 1e3, 100 * (F.max() / Fh - 1), Fr.max() / 1e3))
    print("energy balance: largest |E - E(0)| %.2e of the impact energy" % bal)
    if args.png:
        plt = fdem_io.use_agg()
        fig, a = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
        a.plot(1e6 * (t - t[on[0]]), F / 1e3, "C0", lw=1.5, label="run (force_%s)" % cols[0][6:-2])
        a.plot(1e6 * tr, Fr / 1e3, "k--", lw=1.2, label="Hertz (T %.1f us, F %.3f kN)" % (1e6 * Th, Fh / 1e3))
        a.set_xlim(-0.05 * 1e6 * Th, 1.15 * 1e6 * Th)
        a.set_xlabel("time from first touch (us)")
        a.set_ylabel("contact force (kN)")
        a.set_title("Hertz impact, V = %g m/s: T %+.1f%%, F %+.1f%%" % (V, 100 * (Tc / Th - 1), 100 * (F.max() / Fh - 1)))
        a.legend()
        fdem_io.save_figure(fig, args.png)
        print("wrote %s" % args.png)
    return 0


if __name__ == "__main__":
    fdem_io.run_main(main)
