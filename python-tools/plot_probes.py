#!/usr/bin/python3
"""Plot probe histories (probes.csv of OUTPUT_DIR), optionally against a second run.

Default: for every probe, its vertical displacement uy and vertical velocity vy,
one panel each (rows = probes); in a 3D run (columns NAME_uz) uz and vz, z being
vertical in the examples. The paper plots point A's uy (bottom of the beam at
mid-span) and point B's vy (projectile point in contact).

Select panels with
    --probe NAME      (repeatable or comma list; default: all probes) and
    --quantity Q      (ux, uy, uz, vx, vy, vz; repeatable or comma list; default
                      uy,vy, in 3D uz,vz),
                      one panel per probe and quantity; or
    --panel NAME_Q    (repeatable, e.g. --panel A_uy --panel B_vy): exactly these.

--reference OTHER_DIR overlays OTHER_DIR/probes.csv (e.g. a continuum FEM run
against the FEM-DEM run) and prints, for every panel, the largest difference
(reference interpolated onto this run's times, over the common time range)
relative to this run's peak |value|.

    /usr/bin/python3 plot_probes.py OUTPUT_DIR [--probe A --quantity uy] [--reference DIR] [-o PNG]
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fdem_io  # noqa: E402

LABELS = {"ux": "horizontal displacement", "uy": "vertical displacement",
          "vx": "horizontal velocity", "vy": "vertical velocity",
          "uz": "z displacement", "vz": "z velocity"}  # 3D runs: x, y in plane, z up
LABELS_3D = {"ux": "x displacement", "uy": "y displacement", "vx": "x velocity", "vy": "y velocity"}


def split_list(values):
    out = []
    for v in values or []:
        out += [x.strip() for x in v.split(",") if x.strip()]
    return out


def select_panels(table, probes, quantities, panels):
    """List of (probe, quantity) checked against the table's columns."""
    names = fdem_io.probe_names(table)
    if not names:
        raise fdem_io.FdemIOError("'%s' has no probe columns (NAME_ux, NAME_uy, NAME_vx, NAME_vy)"
                                  % table.path)
    out = []
    if panels:
        for p in panels:
            if "_" not in p or p.rsplit("_", 1)[1] not in fdem_io.PROBE_QUANTITIES:
                raise fdem_io.FdemIOError("--panel '%s' is not NAME_Q with Q in %s" % (p, ", ".join(fdem_io.PROBE_QUANTITIES)))
            out.append(tuple(p.rsplit("_", 1)))
    else:
        for q in quantities:
            if q not in fdem_io.PROBE_QUANTITIES:
                raise fdem_io.FdemIOError("--quantity '%s' is not one of %s" % (q, ", ".join(fdem_io.PROBE_QUANTITIES)))
        for name in probes or names:
            for q in quantities:
                out.append((name, q))
    for name, q in out:
        if "%s_%s" % (name, q) not in table:
            raise fdem_io.FdemIOError("'%s' has no column %s_%s (probes: %s)"
                                      % (table.path, name, q, ", ".join(names)))
    return out


def relative_difference(t, y, tr, yr):
    """max |y - yr(t)| / max |y| over the common time range (NaN if none)."""
    if len(t) == 0 or len(tr) == 0:
        return float("nan")
    order = np.argsort(tr)
    tr, yr = tr[order], yr[order]
    sel = (t >= tr[0]) & (t <= tr[-1])
    if not sel.any():
        return float("nan")
    peak = np.max(np.abs(y))
    diff = np.max(np.abs(y[sel] - np.interp(t[sel], tr, yr)))
    return diff / peak if peak > 0 else (0.0 if diff == 0 else float("inf"))


def plot(table, panels, png, ref=None, label=None, ref_label=None):
    plt = fdem_io.use_agg()
    if table.nrows == 0:
        raise fdem_io.FdemIOError("'%s' has a header but no data rows" % table.path)
    t = table["time"]
    tmax = np.nanmax(t) if ref is None or ref.nrows == 0 else max(np.nanmax(t), np.nanmax(ref["time"]))
    fac, unit = fdem_io.time_unit(tmax)
    rows = sorted(set(p for p, _ in panels), key=[p for p, _ in panels].index)
    cols = sorted(set(q for _, q in panels), key=[q for _, q in panels].index)
    grid = len(panels) > 1 and len(rows) * len(cols) == len(panels)
    if grid:
        nr, nc = len(rows), len(cols)
    else:
        nr, nc = len(panels), 1
    fig, axes = plt.subplots(nr, nc, figsize=(6.0 * nc, 3.2 * nr), squeeze=False,
                             constrained_layout=True)
    results = []
    for k, (name, q) in enumerate(panels):
        ax = axes[rows.index(name), cols.index(q)] if grid else axes[k, 0]
        col = "%s_%s" % (name, q)
        y = table[col]
        peak = np.nanmax(np.abs(y))
        yr = None
        if ref is not None:
            if col not in ref:
                print("warning: reference '%s' has no column %s" % (ref.path, col), file=sys.stderr)
            else:
                yr = ref[col]
                peak = max(peak, np.nanmax(np.abs(yr)) if len(yr) else 0.0)
        if q.startswith("u"):
            yf, yunit = fdem_io.length_unit(peak)
        else:
            yf, yunit = 1.0, "m/s"
        ax.plot(t * fac, y * yf, "C0-", lw=1.4, label=label)
        three_d = "%s_uz" % name in table
        title = "probe %s: %s" % (name, (LABELS_3D if three_d else LABELS).get(q, LABELS[q]))
        if yr is not None:
            ax.plot(ref["time"] * fac, yr * yf, "C3--", lw=1.2, label=ref_label)
            rel = relative_difference(t, y, ref["time"], yr)
            results.append((col, rel))
            title += "  (max diff %.3g of peak)" % rel
            ax.legend(fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("time (%s)" % unit)
        ax.set_ylabel("%s (%s)" % (q, yunit))
        ax.grid(alpha=0.3)
    fdem_io.save_figure(fig, png)
    return results


def main():
    ap = fdem_io.argument_parser(__doc__)
    ap.add_argument("output_dir", help="solver output directory containing probes.csv")
    ap.add_argument("--probe", action="append", metavar="NAME", help="probe(s) to plot")
    ap.add_argument("--quantity", action="append", metavar="Q",
                    help="quantity/quantities: ux, uy, uz, vx, vy, vz (default uy,vy; 3D uz,vz)")
    ap.add_argument("--panel", action="append", metavar="NAME_Q",
                    help="explicit panel, e.g. A_uy (repeatable; overrides --probe/--quantity)")
    fdem_io.add_reference_arguments(ap, "second run to overlay")
    ap.add_argument("-o", "--output", help="PNG to write (default OUTPUT_DIR/probes.png)")
    args = ap.parse_args()

    table = fdem_io.read_probes(args.output_dir)
    ref = fdem_io.read_probes(args.reference) if args.reference else None
    names = fdem_io.probe_names(table)
    default = ["uz", "vz"] if names and "%s_uz" % names[0] in table else ["uy", "vy"]
    panels = select_panels(table, split_list(args.probe), split_list(args.quantity) or default,
                           split_list(args.panel))
    png = args.output or os.path.join(args.output_dir, "probes.png")
    results = plot(table, panels, png, ref, *fdem_io.run_labels(args))
    for col, rel in results:
        print("%s: max difference relative to peak = %.6g" % (col, rel))
    print("wrote %s (%d panel(s): %s)" % (png, len(panels), ", ".join("%s_%s" % p for p in panels)))
    return 0


if __name__ == "__main__":
    fdem_io.run_main(main)
