#!/usr/bin/python3
"""A short, coarse C5 (CASES.md; examples/laminated-beam): the laminated beam
(two 10 mm glass plies on a 4 mm PVB interlayer, 200 mm long, 10 mm out of
plane, bonded interfaces, elastic PVB at the printed density 100 kg/m^3) hit
at mid-span by the 1 kg, 4 x 4 mm steel block, with the example's options but:
the mesh twice as coarse (-fdem_mesh_size_factor 2: h = 2.2 mm, 2,600 cells),
the program's default step (0.35 of the critical one; the example runs the
paper's 0.5 ns), the block 5 um above the glass instead of 50 um (contact
after 1.6 us instead of 16 us: the free flight is nothing to test), to
230 us. The speed is the paper's 3.13 m/s: at 5-20 m/s the coarse beam also
cracks at its top 15-30 mm inside the supporters (hogging there), which the
paper does not show, so the test keeps 3.13 m/s and runs long enough for the
lower ply's flexural crack (first damage at 226 us on this mesh; at
210-220 us before the supporters' contact was fixed, docs/DECISIONS.md 30).

- The upper ply cracks under the projectile ("cracked": a joint with a point
  at damage 1, the fields' joint damage, so a traction-free crack face there;
  the history's broken_joints needs both points): the first cracked joints of
  the upper ply (at 5 us) lie within 4.5 mm of the contact point (0, 0) (the block's
  half-width 2 mm plus about one coarse cell), and at the end at least
  5 upper-ply joints are cracked, all within 10 mm of the axis.
- Bonded (the default): no glass fragment comes off the interlayer: at every
  field output every fragment holding glass cells is `attached` (fragments
  CSV; the cells' fragment numbers from fields.h5).
- The lower ply's first crack starts at its bottom face: every damaged joint
  of the lower ply at the first output that has one (every 0.25 us from 200 us
  on, every 5 us before) lies within
  one element size (2.2 mm) of the bottom face y = -24 mm (a flexural crack;
  damage from the contact would come from its top, 10 mm above).
- The energy balance closes: |total_energy - its start| at every history row
  below 1e-4 of the impact energy 1/2 M v^2 and below a tenth of the
  fracture energy dissipated (so a missing dissipation term would show; measured at 300 us: 6e-6 of
  it, 0.5% of the fracture energy: the modified energy of central
  differences and decision 17's damaged-joint ringing).
- 2 ranks against serial (the serial run above; a deterministic partition),
  to 120 us: before the first damaged joint (2.2 us) every probe value and
  energy column within 1e-9 (relative to the column's largest value) of
  serial: the PVB and the projectile are shared-node regions that the
  partition cuts, whose vertices then sum their cells' forces in another
  order (docs/DECISIONS.md 25, 26), so round-off is allowed, not only bits
  (measured: the same bits until 7.2 us, then differences of one ulp in
  joint_elastic, elastic, contact). After the first damage the joints broken
  at both points at 120 us equal serial's (3; the first ones break at
  83-90 us). The damaged joints and the fracture energy are printed, not
  asserted: the round-off of the vertex sums grows through the damage
  thresholds (measured at 120 us: 19 damaged joints in serial, 15 at 2 ranks,
  fracture energy 36% apart), because which of two near-critical joints
  softens first is decided by the last bits. Bit-identity would need the
  shared vertices to sum every contribution in the serial order (docs/DECISIONS.md 26).

The old code (no interface joints) leaves the plies loose on the interlayer
(the upper ply's fragments are not attached, there is no `attached` column).
"""
import os

import h5py
import numpy as np

import fdemtest as T

OPTS = "examples/laminated-beam/laminated-beam.opts"
DROP = {"-ts_dt", "-ts_max_time", "-fdem_output_dir", "-fdem_output_times", "-fdem_progress_interval",
        "-fdem_history_interval", "-fdem_projectile_initial_velocity"}
V = 3.13            # projectile speed (m/s)
SPEED_NOTE = "the paper's 3.13 m/s"
T_END = 2.4e-4      # s: the lower ply's first damage comes at 226 us in this run
OUT_DT = 2.5e-7     # s: field outputs from T_DENSE on (every 5 us before); a crack runs
T_DENSE = 2.0e-4    # s  about 4 mm in 1 us, so the first output must come within 0.25 us
T_MPI = 1.2e-4      # s: past the first joints broken at both points (83-90 us)
H = 2.2e-3          # coarse element size (1.1 mm x 2)
FIRST_R = 4.5e-3
X_CRACK = 1.0e-2
MIN_BROKEN = 5
BALANCE_TOL = 1e-4
ROUNDOFF = 1e-9
Y_TOP, Y_UP_BOT, Y_LO_TOP, Y_BOT = 0.0, -0.010, -0.014, -0.024
GLASS = 0           # region index of "glass" (mesh order: glass, pvb, projectile, supports)
KE0 = 0.5 * 1.0 * V ** 2


def base_args():
    toks = []
    for line in open(os.path.join(T.ROOT, OPTS)):
        line = line.split("#")[0].split()
        if line and line[0] not in DROP:
            toks += line
    return toks + ["-fdem_mesh_size_factor", "2", "-fdem_mesh_parameters", "gap=5e-6",
                   "-fdem_projectile_initial_velocity", "0,-%g" % V, "-fdem_progress_interval", "0",
                   "-fdem_history_interval", "50"]


def joints_of(g):
    """Damaged joints of one output step: reference midpoints (n, 2), damage, interface flag."""
    if "joints" not in g:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0)
    mid = g["joints/reference"][:].reshape(-1, 2, 2).mean(axis=1)
    return mid, g["joints/damage"][:].ravel(), g["joints/interface"][:].ravel()


times = ",".join("%.6g" % t for t in list(np.arange(5e-6, T_DENSE - 1e-9, 5e-6)) + list(np.arange(T_DENSE, T_END + OUT_DT / 2, OUT_DT)))
_, out = T.run(base_args() + ["-ts_max_time", "%g" % T_END, "-fdem_output_times", times])
h = T.csv(out + "/history.csv")
if "interface_broken_joints" not in h.dtype.names:
    T.check(False, "history.csv has the interface columns (interface joints between the plies and the PVB)")
    T.finish()

first_up = first_lo = None
detached = []
with h5py.File(out + "/fields.h5", "r") as f:
    region = f["mesh/region"][:].ravel()
    n_times = len(times.split(","))
    T.check(len(f["steps"]) >= n_times, "fields.h5: %d output steps for the %d times of -fdem_output_times (none dropped)" % (len(f["steps"]), n_times))
    for s in sorted(f["steps"].keys()):
        g = f["steps"][s]
        t = float(np.ravel(g.attrs["time"])[0])
        mid, dmg, itf = joints_of(g)
        up = (itf == 0) & (mid[:, 1] > Y_UP_BOT)
        lo = (itf == 0) & (mid[:, 1] < Y_LO_TOP)
        if first_up is None and np.any(up & (dmg >= 1)):
            first_up = (t, mid[up & (dmg >= 1)])
        if first_lo is None and np.any(lo & (dmg > 0)):
            first_lo = (t, mid[lo & (dmg > 0)])
        last = (t, mid[up & (dmg >= 1)])
        glass_fragments = np.unique(g["fragment"][:].ravel()[region == GLASS]).astype(int)
        fr = np.genfromtxt(os.path.join(out, "fragments_%s.csv" % s), delimiter=",", names=True)
        att = dict(zip(fr["fragment"].astype(int).ravel(), fr["attached"].astype(int).ravel()))
        detached += [(t, k) for k in glass_fragments if att[k] != 1]
        n_glass_fragments = len(glass_fragments)

# The upper ply cracks under the projectile.
ok = first_up is not None
if ok:
    r = np.hypot(first_up[1][:, 0], first_up[1][:, 1] - Y_TOP)
    ok = np.all(r < FIRST_R)
T.check(ok, "upper ply: first cracked joints (damage 1) at t = %s us, %s mm from the contact point (< %.1f mm)"
        % ("-" if first_up is None else "%.0f" % (1e6 * first_up[0]), "-" if first_up is None else np.round(1e3 * r, 2).tolist(), 1e3 * FIRST_R))
xs = abs(last[1][:, 0])
T.check(len(xs) >= MIN_BROKEN and np.all(xs < X_CRACK),
        "upper ply at %.0f us: %d cracked joints (>= %d), all within %.1f mm of the axis (< %.0f mm), down to y = %.1f mm"
        % (1e6 * last[0], len(xs), MIN_BROKEN, 1e3 * xs.max() if len(xs) else 0, 1e3 * X_CRACK, 1e3 * last[1][:, 1].min() if len(xs) else 0))

# Bonded: every glass fragment attached.
T.check(not detached and h["interface_broken_joints"][-1] == 0,
        "bonded: every glass fragment attached to the interlayer at every output (%d glass fragments at the end; detached: %s); %d interface joints broken"
        % (n_glass_fragments, detached[:5], h["interface_broken_joints"][-1]))

# The lower ply's first crack at its bottom face.
if first_lo is None:
    T.check(False, "lower ply: a damaged joint by %.0f us" % (1e6 * T_END))
else:
    d = first_lo[1][:, 1] - Y_BOT
    T.check(np.all(d < H), "lower ply: first damaged joints at t = %.0f us, %s mm above its bottom face (< one element, %.1f mm)"
            % (1e6 * first_lo[0], np.round(1e3 * d, 2).tolist(), 1e3 * H))

# Energy balance.
err = abs(h["total_energy"] - h["total_energy"][0]).max()
fr_e = h["fracture_dissipated"][-1]
T.check(abs(h["kinetic"][0] / KE0 - 1) < 1e-3 and err < BALANCE_TOL * KE0 and err < 0.1 * fr_e,
        "energy: impact energy %.4f J (1/2 M v^2 = %.4f J); balance off by at most %.2e J (%.1e of it; %.1e of the %.2e J dissipated by fracture)"
        % (h["kinetic"][0], KE0, err, err / KE0, err / fr_e, fr_e))

# 2 ranks against serial: the serial run above is the reference (field output does not
# change the dynamics), the 2-rank run goes to T_MPI without fields.
_, par = T.run(base_args() + ["-ts_max_time", "%g" % T_MPI, "-fdem_write_fields", "0"] + T.SIMPLE, ranks=2)
h2, p2 = T.csv(par + "/history.csv"), T.csv(par + "/probes.csv")
p1 = T.csv(out + "/probes.csv")
# the rows both runs wrote (the 2-rank run's last row is its final step, off the interval)
h2 = h2[np.isin(h2["step"], h["step"])]
h1 = h[np.isin(h["step"], h2["step"])]
p1, p2 = p1[:len(p2)], p2
intact = h1["damaged_joints"] == 0
t_dmg = h1["time"][np.argmin(intact)]
cols = ["kinetic", "elastic", "joint_elastic", "contact", "total_energy"]
worst = max(abs(h1[c][intact] - h2[c][intact]).max() / abs(h1[c]).max() for c in cols)
pin = p1["time"] < t_dmg
pworst = max(abs(p1[c][pin] - p2[c][pin]).max() / abs(p1[c]).max() for c in ("A_uy", "B_vy"))
T.check(np.array_equal(h1["step"], h2["step"]) and intact.sum() > 10 and max(worst, pworst) < ROUNDOFF,
        "2 ranks before fracture (%d history rows to %.1f us): energies within %.1e, probes A_uy, B_vy within %.1e of serial (relative; < %.0e)"
        % (intact.sum(), 1e6 * t_dmg, worst, pworst, ROUNDOFF))
same = np.logical_and.reduce([h1[c] == h2[c] for c in cols])
t_same = h1["time"][np.argmin(same)] if not same.all() else h1["time"][-1]
fd = abs(h1["fracture_dissipated"][-1] / h2["fracture_dissipated"][-1] - 1)
T.check(h1["broken_joints"][-1] == h2["broken_joints"][-1] and h1["broken_joints"][-1] > 0,
        "2 ranks after the first damage, at %.0f us: %d joints broken at both points (serial %d); printed, not asserted: "
        "%d damaged joints (serial %d), the same bits until %.1f us, then round-off that the damage amplifies: "
        "fracture energy %.1f%% apart at the end"
        % (1e6 * h2["time"][-1], h2["broken_joints"][-1], h1["broken_joints"][-1], h2["damaged_joints"][-1], h1["damaged_joints"][-1],
           1e6 * t_same, 100 * fd))
T.finish()
