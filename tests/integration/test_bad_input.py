#!/usr/bin/python3
"""Bad input gets a clear message naming the option or file, and a non-zero
exit, never a crash (signal) or a hang (time-out)."""
import os
import subprocess
import fdemtest as T

GLASS = ["-fdem_bar_density", "2500", "-fdem_bar_youngs_modulus", "70e9", "-fdem_bar_poisson_ratio", "0.2"]
MESH = ["-fdem_mesh", "examples/bar-spall/bar-spall.geo"]
RUN = ["-ts_max_steps", "5", "-fdem_write_fields", "0"]


def without(opts, name):
    i = opts.index(name)
    return opts[:i] + opts[i + 2:]


def replaced(opts, name, value):
    o = list(opts)
    o[o.index(name) + 1] = value
    return o


bad_geo = os.path.join(T.temporary_dir(), "broken.geo")
with open(bad_geo, "w") as f:
    f.write("Point(1) = {0,0,0};\nLine(1) = {1,2};\n")
cases = [
    ("missing mesh file", ["-fdem_mesh", "no/such/mesh.msh"] + GLASS + RUN, ["no/such/mesh.msh", "-fdem_mesh"]),
    ("no mesh at all", GLASS + RUN, ["-fdem_mesh"]),
    ("broken .geo", ["-fdem_mesh", bad_geo] + GLASS + RUN, ["broken.geo"]),
    ("region with no material", MESH + RUN, ["Region 'bar' has no material", "-fdem_bar_density"]),
    ("negative modulus", MESH + replaced(GLASS, "-fdem_bar_youngs_modulus", "-70e9") + RUN, ["-fdem_bar_youngs_modulus", "positive"]),
    ("zero modulus", MESH + replaced(GLASS, "-fdem_bar_youngs_modulus", "0") + RUN, ["-fdem_bar_youngs_modulus"]),
    ("zero density", MESH + replaced(GLASS, "-fdem_bar_density", "0") + RUN, ["-fdem_bar_density", "positive"]),
    ("negative density", MESH + replaced(GLASS, "-fdem_bar_density", "-1") + RUN, ["-fdem_bar_density"]),
    ("Poisson ratio 0.5", MESH + replaced(GLASS, "-fdem_bar_poisson_ratio", "0.5") + RUN, ["-fdem_bar_poisson_ratio", "(-1, 0.5)"]),
    ("Poisson ratio -1.2", MESH + replaced(GLASS, "-fdem_bar_poisson_ratio", "-1.2") + RUN, ["-fdem_bar_poisson_ratio"]),
    ("missing Poisson ratio", MESH + without(GLASS, "-fdem_bar_poisson_ratio") + RUN, ["-fdem_bar_poisson_ratio"]),
    ("dt above the critical step", MESH + GLASS + RUN + ["-ts_dt", "1e-6"], ["-ts_dt", "critical time step", "-fdem_allow_unstable_dt"]),
    ("unknown region in an option", MESH + GLASS + RUN + ["-fdem_glas_density", "2500"], ["-fdem_glas_density", "bar"]),
    ("unknown boundary in -fdem_clamp", MESH + GLASS + RUN + ["-fdem_clamp", "lefty"], ["-fdem_clamp", "lefty", "left"]),
    ("probe outside the mesh", MESH + GLASS + RUN + ["-fdem_probes", "P", "-fdem_probe_P", "5,5"], ["-fdem_probe_P", "outside"]),
    ("no end time", MESH + GLASS + ["-fdem_write_fields", "0"], ["-ts_max_time"]),
]
for name, args, needles in cases:
    try:
        p, _ = T.run(args, expect_ok=False, timeout=60)
    except subprocess.TimeoutExpired:
        T.check(False, "%s: hung (no answer in 60 s)" % name)
        continue
    text = p.stdout + p.stderr
    T.check(p.returncode > 0, "%s: exit code %d (non-zero, not a signal)" % (name, p.returncode))
    missing = [n for n in needles if n not in text]
    T.check(not missing, "%s: message names %s%s" % (name, needles, "" if not missing else " -- missing %s in: %s" % (missing, text[:600])))
    T.check("Segmentation" not in text and "signal" not in text.lower(), "%s: no crash" % name)
T.finish()
