#!/usr/bin/python3
"""Bonded sandwich (decision 25): the first bending frequency of a simply
supported glass / interlayer / glass beam, two plies h = 10 mm on an
interlayer t = 2 mm, span L = 0.5 m (23 times the total thickness 22 mm),
against the partial-interaction value of issue 12:
  f1 = pi/(2 L^2) sqrt(E I_eff/m), E I_eff/b = E (2 h^3 + 6 Gamma h d^2)/12, d = h + t,
  Gamma = 1/(1 + pi^2 E h t/(2 G L^2)),
m the mass per length including the interlayer's (density 100 kg/m^3, the
paper's printed value: 0.4% of m), the interlayer's own stiffness neglected.
Half beam (meshes/laminate-half.geo): the symmetry plane x = L/2 held in x;
simply supported at x = 0 by holding y on the whole end section of both plies
and the interlayer (each ply rotates and slides freely there, as the theory's
support does). The beam starts with the clamped-beam mode's velocity profile;
the modal velocity on sin(pi x/L) (21 probes along the bottom, Simpson),
which filters the other symmetric modes, first vanishes at a quarter period.

- Shared-node glass and interlayer, 2.5 mm x 1.25 mm cells (8 layers a ply):
  G = 3.07 MPa (Gamma = 0.10) and G = 64.5 MPa (Gamma = 0.70) within 3% of f1
  (measured +1.3%, +0.4%: the constant-strain triangles' bending stiffening,
  1.8% and 5.4% on twice coarser cells, i.e. second order), and with the
  interlayer given glass's properties the monolithic beam's
  pi/(2 L^2) sqrt(E H^2/(12 rho)), H = 2h + t, within 1% (measured +0.1%).
- The plies' layer of cells next to the interlayer FEM-DEM (region "skin",
  glass, joints 100 E unbreakable), joined by bonded interface joints (the
  default penalty) to the shared-node interlayer and to the shared-node rest
  of the plies, on 2.5 mm x 2.5 mm cells (FEM-DEM's joint-limited step makes
  the fine mesh too slow for the suite): Gamma = 0.70 within 3% of f1 and the
  interlayer given glass's properties within 1% of the monolithic beam on the
  same cells (shared-node throughout, no interface). On the old code the
  regions are not joined: the skin lies loose between plies and interlayer.
- With contact on, only the cells on the beam's outer boundary can touch:
  none behind a bonded interface (the old code: every interface edge free).
"""
import numpy as np

import fdemtest as T

E, RHO_G, NU_G, H, TI, L = 70e9, 2500.0, 0.2, 0.01, 0.002, 0.5
RHO_I, NU_I = 100.0, 0.45
X = 0.0125 * np.arange(21)  # probes on the bottom face, 0 .. L/2


def f_partial(G):
    gamma = 1 / (1 + np.pi ** 2 * E * H * TI / (2 * G * L ** 2))
    d = H + TI
    EI = E * (2 * H ** 3 + 6 * gamma * H * d ** 2) / 12
    m = 2 * H * RHO_G + TI * RHO_I
    return np.pi / (2 * L ** 2) * np.sqrt(EI / m), gamma


F_MONO = np.pi / (2 * L ** 2) * np.sqrt(E * (2 * H + TI) ** 2 / (12 * RHO_G))


def run(mesh, interlayer, f_expected, skin=False):
    """interlayer: (E, nu, rho); runs to 0.3 of the expected period. Returns the measured first frequency (Hz)."""
    a = ["-fdem_mesh", "tests/integration/meshes/laminate-half.geo", "-fdem_mesh_parameters", mesh + (",skin=1" if skin else ""),
         "-fdem_fix_y", "support", "-fdem_fix_x", "mid", "-fdem_write_fields", "0", "-fdem_progress_interval", "0",
         "-fdem_history_interval", "100", "-ts_max_time", "%.4g" % (0.3 / f_expected),
         "-fdem_pvb_youngs_modulus", str(interlayer[0]), "-fdem_pvb_poisson_ratio", str(interlayer[1]),
         "-fdem_pvb_density", str(interlayer[2]), "-fdem_pvb_discretisation", "fem",
         "-fdem_probes", ",".join("p%d" % i for i in range(21))]
    for i, x in enumerate(X):
        a += ["-fdem_probe_p%d" % i, "%.6f,0" % x]
    regions = ["glass", "pvb"] + (["skin"] if skin else [])
    for r in regions:
        a += ["-fdem_%s_initial_velocity_beam_mode" % r, "0,%g,0.1" % L]
    for r in ["glass"] + (["skin"] if skin else []):
        a += ["-fdem_%s_density" % r, str(RHO_G), "-fdem_%s_youngs_modulus" % r, str(E), "-fdem_%s_poisson_ratio" % r, str(NU_G)]
    a += ["-fdem_glass_discretisation", "fem"]
    if skin:
        a += ["-fdem_skin_joint_penalty", str(100 * E)]
    p, out = T.run(a)
    if skin:
        T.check("interface pvb-skin:" in p.stdout and "interface glass-skin:" in p.stdout and "perfectly bonded" in p.stdout,
                "the skin is joined to the interlayer and to the plies by bonded interface joints (run view)")
    d = T.csv(out + "/probes.csv")
    t = d["time"]
    phi = np.sin(np.pi * X / L)
    v = np.column_stack([d["p%d_vy" % i] for i in range(21)])
    w = np.ones(21); w[1:-1:2] = 4; w[2:-1:2] = 2
    return T.modal_frequency(t, v, phi, w)


def shear(G):
    return (2 * G * (1 + NU_I), NU_I, RHO_I)


GLASS = (E, NU_G, RHO_G)
FINE, COARSE = "nx=200,nyg=8,nyi=2", "nx=100,nyg=4,nyi=1"
for G in (3.07e6, 64.5e6):
    ref, gamma = f_partial(G)
    f = run(FINE, shear(G), ref)
    T.check(abs(f / ref - 1) < 0.03, "shared nodes, G = %.3g Pa (Gamma = %.2f): f1 = %.3f Hz, partial interaction %.3f Hz (%+.2f%%)"
            % (G, gamma, f, ref, 100 * (f / ref - 1)))
f = run(FINE, GLASS, F_MONO)
T.check(abs(f / F_MONO - 1) < 0.01, "shared nodes, interlayer of glass: f1 = %.3f Hz, monolithic beam %.3f Hz (%+.2f%%)" % (f, F_MONO, 100 * (f / F_MONO - 1)))

ref, gamma = f_partial(64.5e6)
f = run(COARSE, shear(64.5e6), ref, skin=True)
T.check(abs(f / ref - 1) < 0.03, "FEM-DEM skin on interface joints, Gamma = %.2f: f1 = %.3f Hz, partial interaction %.3f Hz (%+.2f%%)"
        % (gamma, f, ref, 100 * (f / ref - 1)))
f_mono_mesh = run(COARSE, GLASS, F_MONO)
f = run(COARSE, GLASS, F_MONO, skin=True)
T.check(abs(f / f_mono_mesh - 1) < 0.01, "FEM-DEM skin on interface joints, interlayer of glass: f1 = %.3f Hz, the monolithic beam on the same cells "
        "%.3f Hz (%+.2f%%; closed form %.3f Hz, %+.2f%%)" % (f, f_mono_mesh, 100 * (f / f_mono_mesh - 1), F_MONO, 100 * (f / F_MONO - 1)))

# Contact activity (decision 25): with contact on, the cells behind a bonded
# interface are not on a free surface, so only the cells with a vertex on the
# beam's outer boundary can touch: on the structured 100 x 9 layers of the
# coarse mesh (each quad's two triangles both reach its four sides' corners)
# the bottom and top rows, 2 x 200, and the end columns of the 7 rows between,
# 2 x 2 x 7: 428. The old code made every interface edge free: the five rows
# at the four interfaces active too, 1,408.
a = ["-fdem_mesh", "tests/integration/meshes/laminate-half.geo", "-fdem_mesh_parameters", COARSE + ",skin=1", "-fdem_contact",
     "-fdem_fix_y", "support", "-fdem_fix_x", "mid", "-fdem_write_fields", "0", "-fdem_progress_interval", "0", "-ts_max_steps", "1",
     "-fdem_pvb_density", str(RHO_I), "-fdem_pvb_youngs_modulus", str(shear(64.5e6)[0]), "-fdem_pvb_poisson_ratio", str(NU_I),
     "-fdem_pvb_discretisation", "fem", "-fdem_glass_discretisation", "fem"]
for r in ("glass", "skin"):
    a += ["-fdem_%s_density" % r, str(RHO_G), "-fdem_%s_youngs_modulus" % r, str(E), "-fdem_%s_poisson_ratio" % r, str(NU_G)]
p, _ = T.run(a)
line = [l for l in p.stdout.splitlines() if "elements can touch" in l]
n = int(line[0].split("at the end ")[1].split()[0]) if line else -1
T.check(n == 428, "contact on: %d cells can touch (428: the outer boundary's; none behind a bonded interface)" % n)
T.finish()
