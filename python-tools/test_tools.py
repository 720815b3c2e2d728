#!/usr/bin/python3
"""Smoke test of the python-tools against a solver output directory.

    /usr/bin/python3 test_tools.py [OUTPUT_DIR]

Without OUTPUT_DIR, a synthetic output (make_synthetic_output.py) is written to
a temporary directory and the numbers are checked against the values it was
built with. Every tool is run through subprocess with /usr/bin/python3; each
check prints one line (PASS / FAIL / WARN); the exit code is 1 if any check
failed. With a real OUTPUT_DIR, PNGs go to a temporary directory (the output
directory is only read), and counts are checked against fields.h5 read
directly with h5py (and history.csv / fragments CSVs where they overlap).
"""

import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PY = "/usr/bin/python3"
sys.path.insert(0, HERE)

RESULTS = {"PASS": 0, "FAIL": 0, "WARN": 0}


def report(status, name, detail=""):
    RESULTS[status] += 1
    print("%-4s %s%s" % (status, name, (": " + detail) if detail else ""), flush=True)


def check(name, cond, detail=""):
    report("PASS" if cond else "FAIL", name, detail)
    return cond


def run(tool, *args):
    cmd = [PY, os.path.join(HERE, tool)] + [str(a) for a in args]
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr, " ".join(cmd[1:])


def run_ok(name, tool, *args):
    rc, out, err, cmd = run(tool, *args)
    check(name, rc == 0, "rc=%d (%s)%s" % (rc, cmd, ("\n" + err.strip()) if rc else ""))
    if rc == 0 and err.strip():
        for line in err.strip().splitlines():
            report("WARN", name + " stderr", line)
    return out if rc == 0 else None


def check_png(name, path, min_bytes=8000, min_px=200):
    if not os.path.isfile(path):
        return check(name, False, "%s not written" % path)
    with open(path, "rb") as fh:
        head = fh.read(33)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return check(name, False, "%s is not a PNG" % path)
    w, h = struct.unpack(">II", head[16:24])
    size = os.path.getsize(path)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    img = mpimg.imread(path)[..., :3]
    ink = float(np.mean(np.any(img < 0.9, axis=-1)))
    ok = size >= min_bytes and w >= min_px and h >= min_px and ink > 0.01 and float(img.std()) > 0.02
    return check(name, ok, "%s %dx%d px, %d bytes, %.1f%% non-white" % (path, w, h, size, 100 * ink))


def parse_report(out):
    """render_cracks --report lines -> list of dicts."""
    panels = []
    for line in out.splitlines():
        if line.startswith("panel="):
            d = {}
            for tok in line.split():
                k, v = tok.split("=", 1)
                try:
                    d[k] = int(v)
                except ValueError:
                    try:
                        d[k] = float(v)
                    except ValueError:
                        d[k] = v
            panels.append(d)
    return panels


def h5_counts(outdir):
    """[(step, time, written joints, broken joints)] read directly with h5py."""
    import h5py
    rows = []
    with h5py.File(os.path.join(outdir, "fields.h5"), "r") as f:
        for name, g in f["steps"].items():
            step = int(np.ravel(g.attrs["step"])[0]) if "step" in g.attrs else int(name)
            time = float(np.ravel(g.attrs["time"])[0])
            if "joints" in g:
                jg = g["joints"]
                d = np.ravel(jg["damage"][()])
                if "point_damage" in jg:
                    # decision 28: broken when every point is (counted from the points here)
                    pd = np.ravel(jg["point_damage"][()]).reshape(d.size, -1)
                    nb = int(np.sum(np.all(pd >= 1.0 - 1e-9, axis=1)))
                else:  # files before joints/broken: some point broken
                    nb = int(np.sum(d >= 1.0 - 1e-9))
                rows.append((step, time, d.size, nb))
            else:
                rows.append((step, time, 0, 0))
    return sorted(rows)


def check_xdmf(outdir):
    import h5py
    for fname in ("fields.xdmf", "joints.xdmf"):
        path = os.path.join(outdir, fname)
        if not os.path.isfile(path):
            if fname == "fields.xdmf":
                report("WARN", "xdmf", "%s not found" % path)
            continue
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as exc:
            check("%s parses as XML" % fname, False, str(exc))
            continue
        bad, n = [], 0
        with h5py.File(os.path.join(outdir, "fields.h5"), "r") as f:
            for item in root.iter("DataItem"):
                if item.get("Format", "XML").upper() != "HDF":
                    continue
                n += 1
                ref = (item.text or "").strip()
                h5name, _, dpath = ref.partition(":")
                dims = [int(x) for x in item.get("Dimensions", "").split()]
                if os.path.basename(h5name) != "fields.h5" or dpath not in f:
                    bad.append("%s missing" % ref)
                elif dims and int(np.prod(dims)) != f[dpath].size:
                    bad.append("%s: Dimensions %s but %d values" % (ref, dims, f[dpath].size))
        check("%s: every HDF DataItem exists in fields.h5 with its Dimensions" % fname,
              not bad and n > 0, "%d items%s" % (n, ("; " + "; ".join(bad[:5])) if bad else ""))


def main():
    tmp = tempfile.mkdtemp(prefix="fdem_tools_test_")
    synthetic = len(sys.argv) < 2
    try:
        if synthetic:
            outdir = os.path.join(tmp, "synthetic")
            refdir = os.path.join(tmp, "synthetic_ref")
            run_ok("make_synthetic_output.py", "make_synthetic_output.py", outdir)
            run_ok("make_synthetic_output.py --probe-scale 1.05", "make_synthetic_output.py",
                   refdir, "--probe-scale", "1.05")
            import make_synthetic_output
            expected = make_synthetic_output.EXPECTED
            pngdir = outdir
        else:
            outdir = sys.argv[1]
            if not os.path.isdir(outdir):
                print("error: output directory '%s' does not exist" % outdir, file=sys.stderr)
                return 2
            refdir, expected, pngdir = outdir, None, tmp
        print("testing tools on %s" % outdir)
        do_checks(outdir, refdir, expected, pngdir, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("%d passed, %d failed, %d warnings" % (RESULTS["PASS"], RESULTS["FAIL"], RESULTS["WARN"]))
    return 1 if RESULTS["FAIL"] else 0


def do_checks(outdir, refdir, expected, pngdir, tmp):
    import fdem_io
    synthetic = expected is not None

    # ---- hertz_check: its integrated equation of motion against the closed form
    # (CASES.md's ball: 25 mm steel on glass at 0.5 m/s; 2.868 is Hertz's
    # coefficient to 4 digits, so T agrees to about 1e-4, F to round-off).
    import hertz_check
    Es = hertz_check.effective_modulus(200e9, 0.3, 70e9, 0.2)
    Th, Fh, _ = hertz_check.hertz_closed_form(0.511, 0.025, Es, 0.5)
    tr, Fr = hertz_check.hertz_force_history(0.511, 0.025, Es, 0.5, n=4001)
    check("hertz_check: contact time of m w'' = -k w^1.5 is Hertz's T", abs(tr[-1] / Th - 1) < 5e-4,
          "%.3f us against %.3f us" % (1e6 * tr[-1], 1e6 * Th))
    check("hertz_check: its peak force is Hertz's F", abs(Fr.max() / Fh - 1) < 1e-5, "%.5f kN against %.5f kN" % (Fr.max() / 1e3, Fh / 1e3))
    check("hertz_check: CASES.md's 0.5 m/s ball: T 266 us, F 3.55 kN (E* 55.4 GPa there)",
          abs(1e6 * Th - 266) < 1.5 and abs(Fh / 1e3 - 3.55) < 0.04, "T %.1f us, F %.3f kN, E* %.2f GPa" % (1e6 * Th, Fh / 1e3, Es / 1e9))

    # ---- fdem_io -------------------------------------------------------------
    h = fdem_io.read_history(outdir)
    check("fdem_io.read_history", h.nrows > 0 and all(c in h for c in fdem_io.HISTORY_COLUMNS),
          "%d rows, columns %s" % (h.nrows, ",".join(h.columns)))
    pr = fdem_io.read_probes(outdir)
    names = fdem_io.probe_names(pr)
    check("fdem_io.read_probes", pr.nrows > 0 and names, "%d rows, probes %s" % (pr.nrows, names))
    if synthetic:
        check("probes are A and B", names == expected["probes"], str(names))
    counts = h5_counts(outdir)
    with fdem_io.FieldsFile(outdir) as ff:
        steps = [s.step for s in ff.steps]
        check("fdem_io steps sorted by step number", steps == sorted(steps) and len(steps) > 0,
              "%d steps: %s" % (len(steps), steps[:8]))
        check("fdem_io step times match h5", np.allclose([s.time for s in ff.steps],
                                                         [c[1] for c in counts]))
        m = ff.mesh()
        nc = len(m["cells"])
        ok = m["reference"].shape == (3 * nc, 2) and m["region"].shape == (nc,)
        check("fdem_io.mesh shapes", ok, "%d cells, regions %s" % (nc, np.unique(m["region"]).tolist()))
        if synthetic:
            check("synthetic cell count", nc == expected["ncells"], "%d" % nc)
            check("synthetic steps", steps == expected["steps"], str(steps))
        nojoints = 0
        for s, c in zip(ff.steps, counts):
            d = ff.read_step(s)
            ok = (d["coordinates"].shape == (3 * nc, 2) and d["displacement"].shape == (3 * nc, 2)
                  and d["velocity"].shape == (3 * nc, 2) and d["stress"].shape == (nc, 3)
                  and d["damage"].shape == (nc,) and len(d["joint_damage"]) == c[2]
                  and d["joint_coordinates"].shape == (c[2], 2, 2))
            nojoints += c[2] == 0
            if not ok or s.index < 3 or s.index == len(ff.steps) - 1:
                check("fdem_io.read_step %d" % s.step, ok, "t=%.4g s, %d joints" % (s.time, c[2]))
        if synthetic:
            check("step without a joints group reads as 0 joints", nojoints >= 1)
    frags = fdem_io.fragment_files(outdir)
    if frags:
        t = fdem_io.read_fragments(list(frags.values())[-1])
        check("fdem_io.read_fragments", t.nrows > 0 and all(c in t for c in fdem_io.FRAGMENT_COLUMNS),
              "%d files, last has %d fragments" % (len(frags), t.nrows))
        if synthetic:
            check("fragment CSV cells add up", int(t["cells"].sum()) == nc)
    else:
        report("WARN", "fdem_io.fragment_files", "no fragments_*.csv in %s" % outdir)
    check_xdmf(outdir)

    # ---- --help and errors ------------------------------------------------------
    tools = ["plot_history.py", "plot_probes.py", "render_cracks.py", "make_synthetic_output.py"]
    for tool in tools:
        rc, out, err, _ = run(tool, "--help")
        check("%s --help" % tool, rc == 0 and "usage:" in out)
    missing = os.path.join(tmp, "no_such_dir")
    for tool in tools[:3]:
        rc, out, err, _ = run(tool, missing)
        check("%s missing dir -> exit 2 naming it" % tool, rc == 2 and missing in err, err.strip())
    empty = os.path.join(tmp, "empty_dir")
    os.makedirs(empty, exist_ok=True)
    for tool, fname in (("plot_history.py", "history.csv"), ("plot_probes.py", "probes.csv"),
                        ("render_cracks.py", "fields.h5")):
        rc, out, err, _ = run(tool, empty)
        check("%s missing %s -> exit 2 naming it" % (tool, fname),
              rc == 2 and os.path.join(empty, fname) in err, err.strip())
    bad_step = max(steps) + 12345
    rc, out, err, _ = run("render_cracks.py", outdir, "--step", bad_step, "-o", os.path.join(tmp, "x.png"))
    check("render_cracks.py missing step -> exit 2 naming it", rc == 2 and str(bad_step) in err, err.strip())
    rc, out, err, _ = run("plot_probes.py", outdir, "--probe", "NO_SUCH_PROBE", "-o", os.path.join(tmp, "x.png"))
    check("plot_probes.py unknown probe -> exit 2", rc == 2 and "NO_SUCH_PROBE" in err, err.strip())

    # ---- plot_history -----------------------------------------------------------
    png = os.path.join(pngdir, "history.png")
    args = [outdir] if synthetic else [outdir, "-o", png]
    out = run_ok("plot_history.py", "plot_history.py", *args)
    check_png("plot_history.py PNG", png)
    if out and synthetic:
        err = float(re.search(r"balance_error_max=([-+.eE0-9]+)", out).group(1))
        ke = float(re.search(r"kinetic_final/ref=([-+.eE0-9]+)", out).group(1))
        check("plot_history balance error = 1e-3 (synthetic drift)", abs(err - 1e-3) < 1e-6, "%.6g" % err)
        check("plot_history final kinetic/initial = 0.4", abs(ke - 0.4) < 1e-6, "%.6g" % ke)
    # A second run overlaid (the same directory stands in for it): the figures are this run's own.
    png2 = os.path.join(pngdir, "history-vs.png")
    out2 = run_ok("plot_history.py --reference", "plot_history.py", outdir, "--reference", outdir, "--ref-label", "other", "-o", png2)
    check_png("plot_history.py --reference PNG", png2)
    if out and out2:
        check("plot_history --reference keeps this run's summary", out2.split("(", 1)[1] == out.split("(", 1)[1], out2.strip())

    # ---- plot_probes --------------------------------------------------------------
    png = os.path.join(pngdir, "probes.png")
    args = [outdir] if synthetic else [outdir, "-o", png]
    out = run_ok("plot_probes.py (default: uy, vy of every probe)", "plot_probes.py", *args)
    check_png("plot_probes.py PNG", png)
    if out:
        m_ = re.search(r"\((\d+) panel", out)
        check("plot_probes panels = 2 x probes", m_ and int(m_.group(1)) == 2 * len(names), out.strip())
    png = os.path.join(tmp, "probes_ref.png")
    out = run_ok("plot_probes.py --reference", "plot_probes.py", outdir, "--reference", refdir,
                 "--panel", "%s_uy" % names[0], "--panel", "%s_vy" % names[-1], "-o", png)
    check_png("plot_probes.py --reference PNG", png)
    if out:
        diffs = {k: float(v) for k, v in re.findall(r"(\S+): max difference relative to peak = (\S+)", out)}
        want = 0.05 if synthetic else 0.0
        check("plot_probes reference difference = %g" % want,
              len(diffs) == 2 and all(abs(v - want) < 1e-6 for v in diffs.values()), str(diffs))

    # ---- render_cracks ------------------------------------------------------------
    last = counts[-1]
    png = os.path.join(pngdir, "cracks.png")
    args = [outdir, "--report"] + ([] if synthetic else ["-o", png])
    out = run_ok("render_cracks.py (last step)", "render_cracks.py", *args)
    check_png("render_cracks.py PNG", png)
    rep = parse_report(out or "")
    if check("render_cracks --report: one panel", len(rep) == 1, str(rep)):
        p = rep[0]
        check("render_cracks draws the last step", p["step"] == last[0], "step %s" % p["step"])
        check("render_cracks broken joints = fields.h5 count", p["broken"] == last[3],
              "%d drawn, %d in fields.h5" % (p["broken"], last[3]))
        check("render_cracks written joints = fields.h5 count", p["joints"] == last[2],
              "%d vs %d" % (p["joints"], last[2]))
        check("every damaged joint matches a mesh edge", p["unmatched"] == 0, "unmatched=%d" % p["unmatched"])
        hrow = np.nonzero(h["step"] == last[0])[0] if "step" in h else []
        if len(hrow) and "broken_joints" in h:
            hb = int(h["broken_joints"][hrow[-1]])
            check("broken joints agree with history.csv at step %d" % last[0], hb == last[3],
                  "history %d, fields.h5 %d" % (hb, last[3]))
        if "fragments_csv" in p:
            check("computed fragments = fragments CSV rows", p["fragments"] == p["fragments_csv"],
                  "%d vs %d" % (p["fragments"], p["fragments_csv"]))
        if synthetic:
            check("synthetic: %d broken joints" % expected["broken"][last[0]],
                  p["broken"] == expected["broken"][last[0]], str(p["broken"]))
            check("synthetic: %d fragments" % expected["fragments"][last[0]],
                  p["fragments"] == expected["fragments"][last[0]], str(p["fragments"]))

    # several times: up to 4 output steps spread over the run
    pick = sorted(set(np.linspace(0, len(counts) - 1, min(4, len(counts))).round().astype(int)))
    times = [counts[i][1] for i in pick]
    png = os.path.join(tmp, "cracks_times.png")
    out = run_ok("render_cracks.py --times", "render_cracks.py", outdir, "--times",
                 ",".join("%.17g" % t for t in times), "--report", "-o", png)
    check_png("render_cracks.py --times PNG", png)
    rep = parse_report(out or "")
    if check("render_cracks --times: %d panels" % len(times), len(rep) == len(times), "%d" % len(rep)):
        okb = all(p["step"] == counts[i][0] and p["broken"] == counts[i][3] for p, i in zip(rep, pick))
        check("render_cracks --times: nearest steps and their broken counts", okb,
              "; ".join("step %d broken %d" % (p["step"], p["broken"]) for p in rep))
        if synthetic:
            check("synthetic: broken per step %s" % expected["broken"],
                  [p["broken"] for p in rep] == [expected["broken"][s] for s in expected["steps"]])
            check("synthetic: fragments per step %s" % expected["fragments"],
                  [p["fragments"] for p in rep] == [expected["fragments"][s] for s in expected["steps"]])

    # magnified, zoomed on the broken joints, region colouring
    with fdem_io.FieldsFile(outdir) as ff:
        d = ff.read_step(ff.last_step())
    jc, jd = d["joint_coordinates"], d["joint_damage"]
    x = d["coordinates"]
    lo, hi = x.min(axis=0), x.max(axis=0)
    if len(jd):
        c = jc.reshape(-1, 2)
        lo2, hi2 = c.min(axis=0), c.max(axis=0)
        pad = 0.5 * max((hi2 - lo2).max(), 1e-3 * (hi - lo).max())
        lo, hi = lo2 - pad, hi2 + pad
    png = os.path.join(tmp, "cracks_zoom.png")
    out = run_ok("render_cracks.py --scale 10 --xlim --ylim --color region", "render_cracks.py", outdir,
                 "--scale", 10, "--xlim", "%.9g,%.9g" % (lo[0], hi[0]), "--ylim", "%.9g,%.9g" % (lo[1], hi[1]),
                 "--color", "region", "--report", "-o", png)
    check_png("render_cracks.py zoom PNG", png)
    rep = parse_report(out or "")
    if rep:
        p = rep[0]
        check("zoomed render: same broken count, some in view",
              p["broken"] == last[3] and p["broken_in_view"] <= p["broken"] and
              (p["broken_in_view"] > 0 or last[3] == 0) and p["color"] == "region",
              "broken %d, in view %d" % (p["broken"], p["broken_in_view"]))


if __name__ == "__main__":
    sys.exit(main())
