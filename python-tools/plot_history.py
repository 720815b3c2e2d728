#!/usr/bin/python3
"""Plot the energy history of a FEM-DEM run (history.csv of OUTPUT_DIR).

Panels: (a) the energies over time: kinetic, elastic, joint_elastic,
fracture_dissipated, damping_dissipated, external_work, contact (if the column
exists) and total_energy; (b) kinetic energy normalised by its initial value
(by its maximum when the initial value is 0, e.g. a body load starts the run);
(c) energy-balance error (total_energy - total_energy[0]) divided by the energy
scale (largest |value| of any energy term over the run); (d) broken and damaged
joints over time. The time axis is in ms, µs or ns depending on the run length.
A one-line summary (final normalised kinetic energy, max balance error) is
printed.

    /usr/bin/python3 plot_history.py OUTPUT_DIR [-o PNG]
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fdem_io  # noqa: E402

STYLE = {"kinetic": "C0", "elastic": "C1", "joint_elastic": "C2", "fracture_dissipated": "C3",
         "damping_dissipated": "C4", "external_work": "C5", "contact": "C6",
         "total_energy": "k"}


def energy_scale(h):
    terms = [h[c] for c in fdem_io.ENERGY_COLUMNS if c in h]
    if not terms:
        return 0.0
    return float(np.max(np.abs(np.concatenate(terms))))


def energy_unit(h):
    """The energies' unit: J in 3D (a z force column, or the directory's fields.h5 says
    so), else J for the 2D run's out-of-plane thickness (docs/OUTPUT.md)."""
    if any(c.startswith("force_") and c.endswith("_z") for c in h.columns):
        return "J"
    fields = os.path.join(os.path.dirname(os.path.abspath(h.path)), "fields.h5")
    if os.path.exists(fields):
        try:
            with fdem_io.FieldsFile(fields) as ff:
                if ff.dim == 3:
                    return "J"
        except fdem_io.FdemIOError:
            pass
    return "J per thickness"


def plot(h, png, title=None, reference=None, label=None, ref_label=None):
    plt = fdem_io.use_agg()
    t = h["time"]
    if h.nrows == 0:
        raise fdem_io.FdemIOError("'%s' has a header but no data rows" % h.path)
    fac, unit = fdem_io.time_unit(np.nanmax(t))
    tt = t * fac
    fig, ax = plt.subplots(2, 2, figsize=(12, 8), constrained_layout=True)
    a, b, c, d = ax[0, 0], ax[0, 1], ax[1, 0], ax[1, 1]
    summary = {}

    # (a) energies
    for col in fdem_io.ENERGY_COLUMNS + ["total_energy"]:
        if col in h:
            a.plot(tt, h[col], color=STYLE[col], lw=2.0 if col == "total_energy" else 1.3,
                   ls="--" if col == "total_energy" else "-", label=col)
    missing = [c for c in fdem_io.HISTORY_COLUMNS if c not in h]
    if missing:
        print("warning: '%s' lacks column(s) %s" % (h.path, ", ".join(missing)), file=sys.stderr)
    a.set_title("(a) energies")
    a.set_ylabel("energy (%s)" % energy_unit(h))
    a.legend(fontsize=8, ncol=2)

    # (b) normalised kinetic energy
    if "kinetic" in h:
        ke = h["kinetic"]
        ref, how = ke[0], "initial"
        if not abs(ref) > 0:
            ref, how = np.max(np.abs(ke)), "maximum"
        if abs(ref) > 0:
            b.plot(tt, ke / ref, color=STYLE["kinetic"], label=label)
            if reference is not None and "kinetic" in reference and abs(reference["kinetic"][0]) > 0:
                # The reference normalised by its own initial value: runs of one case on other meshes
                # or steps start with slightly different kinetic energies (a polygonal disc).
                b.plot(reference["time"] * fac, reference["kinetic"] / reference["kinetic"][0], color="0.45", ls="--", label=ref_label)
                b.legend(fontsize=8)
            b.set_ylabel("kinetic / %s kinetic (%.4g J)" % (how, ref))
            summary["kinetic_final_normalised"] = ke[-1] / ref
        else:
            b.text(0.5, 0.5, "kinetic energy is zero", ha="center", transform=b.transAxes)
    else:
        b.text(0.5, 0.5, "no 'kinetic' column", ha="center", transform=b.transAxes)
    b.set_title("(b) normalised kinetic energy")

    # (c) energy balance
    scale = energy_scale(h)
    if "total_energy" in h and scale > 0:
        err = (h["total_energy"] - h["total_energy"][0]) / scale
        c.plot(tt, err, color="k", label=label)
        rscale = energy_scale(reference) if reference is not None and "total_energy" in reference else 0
        if rscale > 0:
            c.plot(reference["time"] * fac, (reference["total_energy"] - reference["total_energy"][0]) / rscale, color="0.45", ls="--", label=ref_label)
            c.legend(fontsize=8)
        c.axhline(0, color="0.6", lw=0.8)
        c.set_ylabel("(total - total[0]) / %.4g J" % scale)
        summary["balance_error_max"] = float(np.max(np.abs(err)))
        c.set_title("(c) energy balance error (max |err| = %.3g)" % summary["balance_error_max"])
    else:
        c.set_title("(c) energy balance error")
        c.text(0.5, 0.5, "no total_energy column" if "total_energy" not in h else "all energies zero",
               ha="center", transform=c.transAxes)

    # (d) joints
    drew = False
    for col, sty in (("broken_joints", "k-"), ("damaged_joints", "C3--")):
        if col in h:
            d.plot(tt, h[col], sty, label=col.replace("_", " "), drawstyle="steps-post")
            if reference is not None and col in reference:
                d.plot(reference["time"] * fac, reference[col], color="0.45", ls="--" if sty.endswith("--") else "-", lw=0.9,
                       label="%s (%s)" % (col.replace("_", " "), ref_label), drawstyle="steps-post")
            drew = True
    if drew:
        d.legend(fontsize=8)
        if "broken_joints" in h:
            summary["broken_final"] = int(h["broken_joints"][-1])
    d.set_title("(d) joints")
    d.set_ylabel("number of joints")

    for axis in (a, b, c, d):
        axis.set_xlabel("time (%s)" % unit)
        axis.grid(alpha=0.3)
    fig.suptitle(title or h.path)
    fdem_io.save_figure(fig, png)
    return summary


def main():
    ap = fdem_io.argument_parser(__doc__)
    ap.add_argument("output_dir", help="solver output directory containing history.csv")
    ap.add_argument("-o", "--output", help="PNG to write (default OUTPUT_DIR/history.png)")
    ap.add_argument("--title", help="figure title (default: the history.csv path)")
    fdem_io.add_reference_arguments(ap, "second run to overlay in (b)-(d), dashed grey")
    args = ap.parse_args()
    h = fdem_io.read_history(args.output_dir)
    png = args.output or os.path.join(args.output_dir, "history.png")
    ref = fdem_io.read_history(args.reference) if args.reference else None
    s = plot(h, png, args.title, ref, *fdem_io.run_labels(args))
    parts = ["rows=%d" % h.nrows]
    if "kinetic_final_normalised" in s:
        parts.append("kinetic_final/ref=%.6g" % s["kinetic_final_normalised"])
    if "balance_error_max" in s:
        parts.append("balance_error_max=%.3e" % s["balance_error_max"])
    if "broken_final" in s:
        parts.append("broken_final=%d" % s["broken_final"])
    print("wrote %s (%s)" % (png, ", ".join(parts)))
    return 0


if __name__ == "__main__":
    fdem_io.run_main(main)
