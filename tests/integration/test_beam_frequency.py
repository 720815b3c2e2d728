#!/usr/bin/python3
"""beam-vibration: the first bending frequency of the clamped-clamped glass
beam (CASES.md: 27.2 Hz; 27.196 Hz from f1 = 4.730^2/(2 pi L^2) sqrt(EI/(rho A)))
within 2% for the FEM-DEM run, and the conventional shared-node FEM run of the
same mesh within 1% of it. The half beam (symmetry at mid-span) starts with the
first-mode velocity; the modal velocity (20 probes, Simpson projection on the
mode shape, which filters the higher modes) first vanishes at a quarter period."""
import numpy as np
import fdemtest as T

BETA = 4.730040744862704
F_REF = BETA ** 2 / (2 * np.pi * 2.0 ** 2) * np.sqrt(70e9 * 0.02 ** 2 / 12 / 2500.0)


def frequency(out):
    d = T.csv(out + "/probes.csv")
    t = d["time"]
    x = np.array([0.0] + [0.05 * i for i in range(1, 21)])
    s = (np.cosh(BETA) - np.cos(BETA)) / (np.sinh(BETA) - np.sin(BETA))
    xi = x / 2
    phi = np.cosh(BETA * xi) - np.cos(BETA * xi) - s * (np.sinh(BETA * xi) - np.sin(BETA * xi))
    v = np.column_stack([np.zeros_like(t)] + [d["p%d_vy" % i] for i in range(1, 21)])
    w = np.ones(21); w[1:-1:2] = 4; w[2:-1:2] = 2; w *= 0.05 / 3
    return T.modal_frequency(t, v, phi, w)


f = {}
for disc in ["fdem", "fem"]:
    _, out = T.run(["-options_file", "tests/integration/beam_half.opts", "-fdem_beam_discretisation", disc])
    f[disc] = frequency(out)
T.check(abs(f["fdem"] / F_REF - 1) < 0.02, "FEM-DEM f1 = %.3f Hz vs %.3f Hz (%+.2f%%)" % (f["fdem"], F_REF, 100 * (f["fdem"] / F_REF - 1)))
T.check(abs(f["fem"] / f["fdem"] - 1) < 0.01, "shared-node FEM f1 = %.3f Hz vs FEM-DEM (%+.2f%%)" % (f["fem"], 100 * (f["fem"] / f["fdem"] - 1)))
T.finish()
