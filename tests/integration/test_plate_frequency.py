#!/usr/bin/python3
"""plate-vibration: the first bending frequency of C6's clamped circular glass
plate (a = 50 mm, h = 4 mm, E 70 GPa, nu 0.23, rho 2500), a quarter with symmetry
planes, shared-node FEM tetrahedra, started with the thin plate's first-mode
velocity. 21 probes along the radius at mid-depth give the modal velocity
(Simpson projection on the mode shape with weight r, which filters the other
axisymmetric modes); its first zero is at a quarter period.

Checks (issue 13): with 6 tetrahedra through the thickness (lc = h/6) the
frequency is within 3% of the thin-plate value 10.2158/(2 pi a^2) sqrt(D/(rho h));
the meshes with 2, 4 and 6 layers converge at the order of linear elements
(frequency error ~ size^2: observed order between 1.5 and 2.5), and the value
they extrapolate to agrees within 1% with the Mindlin plate's, computed here
from its Bessel-function frequency equation (h/a = 0.08: shear and rotary
inertia lower the thin-plate value by 1.6%; the 1% allows for the
terms of higher order in the extrapolation and the 3D effects Mindlin's
plate leaves out)."""
import math

import numpy as np
import fdemtest as T

E, NU, RHO, A, H = 70e9, 0.23, 2500.0, 0.05, 0.004
D = E * H ** 3 / (12 * (1 - NU ** 2))
LAMBDA = 3.1962206165825413  # first root of J0 I1 + I0 J1 = 0 (clamped thin plate), lambda^2 = 10.2158
F_THIN = LAMBDA ** 2 / (2 * math.pi * A ** 2) * math.sqrt(D / (RHO * H))


def bessel(n, x, modified):
    """J_n(x) (or I_n(x) when modified) by its power series: x < 10 here."""
    s, term, k = 0.0, (x / 2) ** n / math.factorial(n), 0
    while abs(term) > 1e-17 * max(1.0, abs(s)) or k < 5:
        s += term
        k += 1
        term *= (1 if modified else -1) * (x / 2) ** 2 / (k * (k + n))
    return s


def mindlin_frequency():
    """First axisymmetric frequency of the clamped Mindlin plate (shear factor 5/6):
    w = A1 J0(d1 r) + A2 I0(b r), psi = A1 c1 J1(d1 r) + A2 c2 I1(b r), w(a) = psi(a) = 0."""
    kgh, inertia = 5.0 / 6.0 * E / (2 * (1 + NU)) * H, RHO * H ** 3 / 12

    def det(omega):
        rw = RHO * H * omega ** 2
        # (kGh d^2 - rho h w^2)(-D d^2 - kGh + I w^2) + (kGh)^2 d^2 = 0, quadratic in d^2
        x1, x2 = sorted(np.roots([-kgh * D, kgh * (inertia * omega ** 2 - kgh) + rw * D + kgh ** 2, rw * (kgh - inertia * omega ** 2)]).real)[::-1]
        d1, b = math.sqrt(x1), math.sqrt(-x2)
        c1, c2 = (kgh * x1 - rw) / (kgh * d1), -(kgh * b * b + rw) / (kgh * b)
        return bessel(0, d1 * A, False) * c2 * bessel(1, b * A, True) - bessel(0, b * A, True) * c1 * bessel(1, d1 * A, False)

    lo, hi = 0.8 * 2 * math.pi * F_THIN, 1.0 * 2 * math.pi * F_THIN
    assert det(lo) * det(hi) < 0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if det(lo) * det(mid) <= 0 else (mid, hi)
    return 0.5 * (lo + hi) / (2 * math.pi)


def frequency(out):
    d = T.csv(out + "/probes.csv")
    t = d["time"]
    rho = np.arange(21) / 20.0
    mode = np.array([bessel(0, LAMBDA * r, False) - bessel(0, LAMBDA, False) / bessel(0, LAMBDA, True) * bessel(0, LAMBDA * r, True) for r in rho])
    v = np.column_stack([d["p%d_vz" % i] for i in range(21)])
    w = np.ones(21); w[1:-1:2] = 4; w[2:-1:2] = 2; w *= rho / (3 * 20)
    return T.modal_frequency(t, v, mode, w)


layers = [2, 4, 6]
f = {}
for n in layers:
    _, out = T.run(["-options_file", "examples/plate-vibration/plate-vibration.opts", "-fdem_mesh_parameters", "layers=%d" % n])
    f[n] = frequency(out)
    print("layers %d: f1 = %.1f Hz (%+.2f%% of the thin plate's %.1f Hz)" % (n, f[n], 100 * (f[n] / F_THIN - 1), F_THIN))
T.check(abs(f[6] / F_THIN - 1) < 0.03, "6 layers: f1 = %.1f Hz within 3%% of the thin plate's %.1f Hz (%+.2f%%)" % (f[6], F_THIN, 100 * (f[6] / F_THIN - 1)))

# f(n) = f_inf + C n^-p: the order p from the three meshes (bisection on the ratio of differences)
ratio = (f[2] - f[4]) / (f[4] - f[6])
g = lambda p: (2.0 ** -p - 4.0 ** -p) / (4.0 ** -p - 6.0 ** -p) - ratio
lo, hi = 0.5, 4.0
if g(lo) * g(hi) < 0:
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if g(lo) * g(mid) <= 0 else (mid, hi)
p = 0.5 * (lo + hi)
T.check(1.5 < p < 2.5, "observed order of convergence %.2f (linear elements: 2)" % p)
f_inf = f[6] - (f[4] - f[6]) * 6.0 ** -p / (4.0 ** -p - 6.0 ** -p)
f_mindlin = mindlin_frequency()
T.check(abs(f_inf / f_mindlin - 1) < 0.01, "extrapolated f1 = %.1f Hz within 1%% of the Mindlin plate's %.1f Hz (%+.2f%%; thin plate %.1f Hz)"
        % (f_inf, f_mindlin, 100 * (f_inf / f_mindlin - 1), F_THIN))
T.finish()
