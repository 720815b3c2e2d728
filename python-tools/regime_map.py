#!/usr/bin/python3
"""Regime table, regime map and contact sheet of a sweep (sweep.py) of beam impacts.

Reads STUDY/sweep.csv (the table sweep.py collects) and each completed case's
output directory, and writes into --out (default the first STUDY); several STUDY
directories (one study run as several sweeps, e.g. cases that need other numerical
options) give one table, map and sheet, in the order given:

    regimes.csv        one row per completed case with exactly the columns
                       parameter,value,tensile_strength,fracture_energy,speed,regime,
                       broken_joints,fragments,fracture_dissipated,kinetic_final
                       (SI: Pa, J/m^2, m/s, J for the run's thickness)
    regime_map.png     (a) the paper's map (Sec. 5): the projectile's impact kinetic
                       energy M v^2 / 2 against Gf h (h the beam depth), one marker
                       per regime; (b) the regime of each run along its parameter
    contact_sheet.png  every run's crack pattern at its last output (render_cracks.py's
                       drawing, zoomed on the impact zone), labelled with its
                       parameter, value and regime

M is the projectile's mass as the run wrote it: the row of fragments_00000000.csv
of the fragment the projectile's cells are in (the projectile is a body of its own,
docs/OUTPUT.md); h is the glass's reference depth. The regime is sweep.csv's
(classify_regime.py, docs/REGIMES.md), classified again if the table has none.

    /usr/bin/python3 regime_map.py STUDY [STUDY ...] [--out DIR] [--xlim a,b --ylim c,d] [--cols N]
"""

import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import classify_regime  # noqa: E402
import fdem_io  # noqa: E402
import render_cracks  # noqa: E402

COLUMNS = ["parameter", "value", "tensile_strength", "fracture_energy", "speed", "regime",
           "broken_joints", "fragments", "fracture_dissipated", "kinetic_final"]
STYLE = {"local": ("o", "tab:green"), "bending": ("s", "tab:blue"),
         "cone": ("^", "tab:orange"), "punching": ("X", "tab:red")}
PARAMETER_LABEL = {"ft": "ft (MPa)", "Gf": "Gf (N/m)", "v": "v (m/s)"}
PARAMETER_SCALE = {"ft": 1e-6}


def read_sweep(study):
    """Rows of STUDY/sweep.csv as dicts of strings."""
    path = fdem_io.output_file(study, "sweep.csv")
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def projectile_mass(outdir, projectile):
    """Mass (kg, for the thickness) of the fragment holding the projectile at the first output."""
    with fdem_io.FieldsFile(outdir) as ff:
        first = ff.steps[0]
        frag = ff.read_step(first, ["fragment"]).get("fragment")
        region = ff.mesh()["region"]
    files = fdem_io.fragment_files(outdir)
    if frag is None or first.step not in files:
        raise fdem_io.FdemIOError("%s: no fragment field or fragments_%08d.csv at the first output"
                                  % (outdir, first.step))
    ids = np.unique(np.rint(np.asarray(frag, float)[region == projectile]).astype(int))
    if len(ids) != 1:
        raise fdem_io.FdemIOError("%s: the projectile is in %d fragments at the first output" % (outdir, len(ids)))
    table = fdem_io.read_fragments(files[first.step])
    table.require("mass")
    return float(table["mass"][table["fragment"] == ids[0]][0])


def study_rows(study, sweep_rows):
    """regimes.csv rows plus, per row, its directory, M, h and impact energy."""
    rows = []
    for r in sweep_rows:
        if r["status"] != "completed":
            print("warning: %s is %s: left out" % (r["case"], r["status"]), file=sys.stderr)
            continue
        d = os.path.join(study, r["case"])
        regions = classify_regime.read_log(os.path.join(d, "run.log")).get("regions", {})
        glass = regions["glass"][0] if "glass" in regions else 0
        projectile = regions["projectile"][0] if "projectile" in regions else 1
        with fdem_io.FieldsFile(d) as ff:
            beam = classify_regime.beam_geometry(ff.mesh(), glass, projectile)
        mass = projectile_mass(d, projectile)
        regime = r.get("regime") or classify_regime.classify(d)["regime"]
        row = {k: r[k] for k in COLUMNS if k != "regime"}
        if "__" not in r["parameter"]:   # one parameter (a grid's values stay as sweep.csv has them)
            row["value"] = "%.9g" % float(r["value"])
        row["regime"] = regime
        speed = float(r["speed"])
        rows.append({"row": row, "dir": d, "mass": mass, "h": beam["h"], "xp": beam["xp"],
                     "yt": beam["yt"], "energy": 0.5 * mass * speed ** 2,
                     "gfh": float(r["fracture_energy"]) * beam["h"]})
    if not rows:   # the others may still make a table (e.g. a study's stiff runs not yet done)
        sys.stderr.write("regime_map.py: warning: %s/sweep.csv has no completed case; left out\n" % study)
    return rows


def write_regimes(rows, path):
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow(r["row"])


def label(row):
    p = row["parameter"]
    if "__" in p:
        return " ".join("%s=%s" % pv for pv in zip(p.split("__"), row["value"].split("__")))
    return "%s = %.4g" % (p, float(row["value"]) * PARAMETER_SCALE.get(p, 1.0))


def plot_map(rows, png):
    """(a) M v^2/2 against Gf h, one marker per regime; (b) regime along each parameter."""
    plt = fdem_io.use_agg()
    from matplotlib.transforms import offset_copy
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 5.2), constrained_layout=True,
                               gridspec_kw={"width_ratios": [1.1, 1]})
    seen = {}
    for r in rows:   # runs at the same point (the ft series) side by side
        key = (round(r["gfh"], 12), round(r["energy"], 9))
        seen[key] = seen.get(key, 0) + 1
    placed = {}
    for r in rows:
        key = (round(r["gfh"], 12), round(r["energy"], 9))
        k = placed.get(key, 0)
        placed[key] = k + 1
        n = seen[key]
        marker, color = STYLE[r["row"]["regime"]]
        dx = 11.0 * (k - (n - 1) / 2)    # points: side by side whatever the axis range
        shifted = offset_copy(a.transData, fig=fig, x=dx, y=0.0, units="points")
        a.scatter([r["gfh"]], [r["energy"]], marker=marker, color=color, s=70, edgecolors="k",
                  zorder=3, transform=shifted)
        a.annotate(label(r["row"]), (r["gfh"], r["energy"]), textcoords="offset points",
                   xytext=(dx, 8), fontsize=7, rotation=60 if n > 1 else 0)
    for regime, (marker, color) in STYLE.items():
        a.scatter([], [], marker=marker, color=color, s=70, edgecolors="k", label=regime)
    gfh = np.array([r["gfh"] for r in rows])
    energy = np.array([r["energy"] for r in rows])
    pad = 0.15 * (np.ptp(gfh) or gfh.max())   # the markers' offset transform sets no limits
    a.set_xlim(gfh.min() - pad, gfh.max() + pad)
    a.set_yscale("log")
    a.set_ylim(energy[energy > 0].min() / 2, energy.max() * 3)
    a.set_xlabel("Gf h (J/m: fracture energy x beam depth)")
    a.set_ylabel("impact kinetic energy M v$^2$/2 (J, for the thickness)")
    a.set_title("(a) regime map")
    a.legend(fontsize=8, loc="lower right")
    a.grid(alpha=0.3, which="both")
    params = [p for p in dict.fromkeys(r["row"]["parameter"] for r in rows) if "__" not in p]
    if not params:
        b.text(0.5, 0.5, "a grid of parameters: see (a)", ha="center", transform=b.transAxes)
    order = list(STYLE)
    for i, p in enumerate(params):
        sub = [r for r in rows if r["row"]["parameter"] == p]
        vals = np.array([float(r["row"]["value"]) for r in sub])
        lo, hi = vals.min(), vals.max()
        pos = (vals - lo) / (hi - lo) if hi > lo else np.full(len(vals), 0.5)
        for x, r, v in zip(pos, sub, vals):
            marker, color = STYLE[r["row"]["regime"]]
            y = i + 0.12 * (order.index(r["row"]["regime"]) - 1.5)
            b.scatter([x], [y], marker=marker, color=color, s=70, edgecolors="k", zorder=3)
            b.annotate("%.3g" % (v * PARAMETER_SCALE.get(p, 1.0)), (x, y), textcoords="offset points",
                       xytext=(0, 7), ha="center", fontsize=7)
    b.set_yticks(range(len(params)))
    b.set_yticklabels([PARAMETER_LABEL.get(p, p) for p in params])
    b.set_ylim(-0.6, len(params) - 0.4)
    b.set_xlim(-0.08, 1.08)
    b.set_xticks([])
    b.set_xlabel("value within its series (low to high; labels: the value)")
    b.set_title("(b) regime along each parameter (one at a time)")
    fdem_io.save_figure(fig, png, dpi=150)


def plot_contact_sheet(rows, png, xlim=None, ylim=None, cols=None):
    """Each run's cracks at its last output, zoomed on the impact zone (render_cracks.draw_panel)."""
    plt = fdem_io.use_agg()
    from matplotlib.colors import Normalize
    h, xp, yt = rows[0]["h"], rows[0]["xp"], rows[0]["yt"]
    view = [xlim or (xp - 3 * h, xp + 3 * h), ylim or (yt - 1.5 * h, yt + 0.75 * h)]
    aspect = (view[0][1] - view[0][0]) / (view[1][1] - view[1][0])
    nr, nc = render_cracks.layout(len(rows), aspect, cols)
    pw = min(5.0, 16.0 / nc)
    fig, axes = plt.subplots(nr, nc, figsize=(pw * nc + 0.8, (pw / aspect + 0.5) * nr),
                             squeeze=False, constrained_layout=True)
    norm = Normalize(0.0, 1.0)
    for k, r in enumerate(rows):
        ax = axes[k // nc, k % nc]
        rend = render_cracks.Renderer(r["dir"])
        try:
            p = rend.panel_data(rend.ff.last_step())
        finally:
            rend.ff.close()
        fac, unit = fdem_io.time_unit(p["info"].time)
        render_cracks.draw_panel(ax, rend.mesh, p, view, 0.0, 0.0, "plasma_r", norm, fac, unit)
        ax.set_title("%s: %s  (t = %.3g %s)" % (label(r["row"]), r["row"]["regime"], p["info"].time * fac, unit),
                     fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    for k in range(len(rows), nr * nc):
        axes[k // nc, k % nc].set_visible(False)
    sm = plt.cm.ScalarMappable(norm=norm, cmap="plasma_r")
    fig.colorbar(sm, ax=axes.ravel().tolist(), shrink=0.6, aspect=30, pad=0.01).set_label(
        "joint damage (black: broken)")
    fdem_io.save_figure(fig, png, dpi=130)


def main():
    ap = fdem_io.argument_parser(__doc__)
    ap.add_argument("study", nargs="+", help="the sweep's --out directory (sweep.csv and one directory per case); several are one table")
    ap.add_argument("--out", help="directory for regimes.csv, regime_map.png, contact_sheet.png (default the first STUDY)")
    ap.add_argument("--xlim", metavar="A,B", help="x range of the contact sheet (m; default xp +- 3 h)")
    ap.add_argument("--ylim", metavar="C,D", help="y range of the contact sheet (m; default top - 1.5 h to top + 0.75 h)")
    ap.add_argument("--cols", type=int, help="panels per row of the contact sheet")
    args = ap.parse_args(render_cracks.join_negative_values(sys.argv[1:], ("--xlim", "--ylim")))
    out = args.out or args.study[0]
    os.makedirs(out, exist_ok=True)
    rows = [r for study in args.study for r in study_rows(study, read_sweep(study))]
    if not rows:
        raise fdem_io.FdemIOError("no completed case in %s" % ", ".join(args.study))
    paths = [os.path.join(out, n) for n in ("regimes.csv", "regime_map.png", "contact_sheet.png")]
    write_regimes(rows, paths[0])
    plot_map(rows, paths[1])
    plot_contact_sheet(rows, paths[2],
                       render_cracks.parse_pair(args.xlim, "--xlim") if args.xlim else None,
                       render_cracks.parse_pair(args.ylim, "--ylim") if args.ylim else None, args.cols)
    for r in rows:
        print("%-10s %-9s M = %.9g kg  M v^2/2 = %.9g J  Gf h = %.6g J/m"
              % (label(r["row"]), r["row"]["regime"], r["mass"], r["energy"], r["gfh"]))
    print("wrote %s" % ", ".join(paths))
    return 0


if __name__ == "__main__":
    fdem_io.run_main(main)
