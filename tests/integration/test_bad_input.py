#!/usr/bin/python3
"""Bad input gets a clear message and a non-zero exit, never a crash (signal),
a hang (time-out) or a run that goes on with a wrong value: for every case the
first line of the error names the option or file, no file written holds a NaN,
and nothing is written outside the output directory. Good input next to each
bad case still runs (a body at rest, -ts_type rk at the default step, a region
named with a space, every example's options file)."""
import glob
import os
import re
import subprocess
import tempfile
import fdemtest as T

# Every directory of this test (scratch files, each run's output) under one parent of its
# own, so that what a run writes beside its output directory shows (the machine's /tmp is shared).
tempfile.tempdir = T.temporary_dir()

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


# A 10 mm square of 14 triangles: set-up takes milliseconds.
scratch = T.temporary_dir()


def write(name, text):
    path = os.path.join(scratch, name)
    with open(path, "w") as f:
        f.write(text)
    return path


SQUARE = """DefineConstant[ lc = {5e-3, Name "lc"} ];
Point(1) = {0, 0, 0, lc}; Point(2) = {0.01, 0, 0, lc}; Point(3) = {0.01, 0.01, 0, lc}; Point(4) = {0, 0.01, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("plate") = {1}; Physical Curve("left") = {4}; Physical Curve("right") = {2};
"""
tiny_geo = write("tiny.geo", SQUARE)
pane_geo = write("pane.geo", SQUARE.replace('"plate"', '"glass pane"').replace('"left"', '"left edge"'))
bad_geo = write("broken.geo", "Point(1) = {0,0,0};\nLine(1) = {1,2};\n")
syntax_geo = write("syntax.geo", "Point(1) = {0,0,0};\nLine(1) = {1,2;\n")
garbage_msh = write("garbage.msh", "%$#!\x01 not a mesh\n")
empty_msh = write("empty.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n")
second_order_msh = os.path.join(scratch, "order2.msh")
subprocess.run(["gmsh", "-2", "-order", "2", "-format", "msh22", tiny_geo, "-o", second_order_msh], capture_output=True, check=True)

PLATE = ["-fdem_plate_density", "2500", "-fdem_plate_youngs_modulus", "70e9", "-fdem_plate_poisson_ratio", "0.2"]
TINY = ["-fdem_mesh", tiny_geo] + PLATE + ["-fdem_plate_initial_velocity", "1,0", "-fdem_clamp", "left"] + RUN
BREAKABLE = ["-fdem_plate_tensile_strength", "30e6", "-fdem_plate_fracture_energy", "4"]
PROBE = ["-fdem_probes", "P", "-fdem_probe_P"]
BEAM = ["-options_file", "tests/integration/beam_short.opts", "-fdem_write_fields", "0", "-fdem_progress_interval", "0"]

# A 3D bar of tetrahedra (tests/integration/meshes/bar-wave-3d.geo, 20 mm long).
BAR3 = ["-fdem_mesh", "tests/integration/meshes/bar-wave-3d.geo", "-fdem_mesh_parameters", "L=0.02", "-fdem_bar_density", "2500",
        "-fdem_bar_youngs_modulus", "70e9", "-fdem_bar_poisson_ratio", "0.2"] + RUN

# (what, options, phrases the first line of the error must hold)
cases = [
    ("2D gravity on a 3D mesh", BAR3 + ["-fdem_gravity", "0,-9.81"], ["-fdem_gravity has 2 components", "gx,gy,gz"]),
    ("2D probe on a 3D mesh", BAR3 + PROBE + ["0.01,0.001"], ["-fdem_probe_P has 2 coordinates", "x,y,z"]),
    ("2D initial velocity on a 3D mesh", BAR3 + ["-fdem_bar_initial_velocity", "1,0"], ["-fdem_bar_initial_velocity", "exactly 3"]),
    ("-fdem_fix_z on a 2D mesh", TINY + ["-fdem_fix_z", "right"], ["-fdem_fix_z right", "2D"]),
    ("thickness on a 3D mesh", BAR3 + ["-fdem_thickness", "0.01"], ["-fdem_thickness", "3D"]),
    ("plane strain on a 3D mesh", BAR3 + ["-fdem_plane_strain"], ["-fdem_plane_strain", "3D"]),
    ("plate mode on a 2D mesh", TINY + ["-fdem_plate_initial_velocity_plate_mode", "0,0,0.01,1"], ["-fdem_plate_initial_velocity_plate_mode", "2D"]),
    ("more probes than are read", TINY + ["-fdem_probes", ",".join("P%d" % i for i in range(40))], ["-fdem_probes has 32 or more entries", "at most 31"]),
    ("plate mode of zero radius", BAR3 + ["-fdem_bar_initial_velocity_plate_mode", "0,0,0,1"], ["-fdem_bar_initial_velocity_plate_mode", "a > 0"]),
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
    ("probe outside the mesh", MESH + GLASS + RUN + PROBE + ["5,5"], ["-fdem_probe_P", "outside"]),
    ("no end time", MESH + GLASS + ["-fdem_write_fields", "0"], ["-ts_max_time"]),
    # time stepping: a step that never advances, runs backwards or is NaN; a negative end
    ("zero step", TINY + ["-ts_dt", "0"], ["-ts_dt 0 ", "positive"]),
    ("negative step", TINY + ["-ts_dt", "-1e-10"], ["-ts_dt -1e-10", "positive"]),
    ("NaN step", TINY + ["-ts_dt", "nan"], ["-ts_dt nan", "positive"]),
    ("no power iteration", TINY + ["-fdem_critical_dt_iterations", "0"], ["-fdem_critical_dt_iterations 0"]),
    ("negative end time", TINY + ["-ts_max_time", "-1"], ["-ts_max_time -1", ">= 0"]),
    ("negative step count", TINY + ["-ts_max_steps", "-3"], ["-ts_max_steps -3", ">= 0"]),
    ("negative output interval", TINY + ["-fdem_output_interval", "-1"], ["-fdem_output_interval -1", ">= 0"]),
    ("output interval below the step", TINY + ["-fdem_write_fields", "1", "-fdem_output_interval", "1e-9"], ["-fdem_output_interval 1e-09", "time step"]),
    ("implicit scheme beuler", TINY + ["-ts_type", "beuler"], ["-ts_type beuler", "explicit", "fdemcd", "rk"]),
    ("implicit scheme cn", TINY + ["-ts_type", "cn"], ["-ts_type cn", "explicit"]),
    ("implicit scheme bdf", TINY + ["-ts_type", "bdf"], ["-ts_type bdf", "explicit"]),
    ("implicit scheme arkimex", TINY + ["-ts_type", "arkimex"], ["-ts_type arkimex", "explicit"]),
    ("split-RHS scheme", TINY + ["-ts_type", "basicsymplectic"], ["-ts_type basicsymplectic", "explicit"]),
    ("misspelt PETSc option", TINY + ["-ts_dtt", "1e-9"], ["-ts_dtt", "-fdem_allow_unused_options"]),
    # numbers
    ("number that does not parse (FDem)", TINY + ["-fdem_plate_density", "2.5e3kg"], ["-fdem_plate_density 2.5e3kg", "not a number"]),
    ("number that does not parse (TS)", TINY + ["-ts_dt", "abc"], ["-ts_dt abc", "not a number"]),
    ("integer that does not parse", TINY + ["-ts_max_steps", "1.5"], ["-ts_max_steps 1.5", "integer"]),
    ("infinite Young's modulus", TINY + ["-fdem_plate_youngs_modulus", "inf"], ["-fdem_plate_youngs_modulus inf"]),
    ("NaN density", TINY + ["-fdem_plate_density", "nan"], ["-fdem_plate_density nan"]),
    ("NaN Poisson ratio", TINY + ["-fdem_plate_poisson_ratio", "nan"], ["-fdem_plate_poisson_ratio nan"]),
    ("infinite viscosity", TINY + ["-fdem_plate_viscosity", "inf"], ["-fdem_plate_viscosity inf"]),
    ("infinite tensile strength", TINY + ["-fdem_plate_tensile_strength", "inf", "-fdem_plate_fracture_energy", "4"], ["-fdem_plate_tensile_strength inf"]),
    ("infinite fracture energy", TINY + ["-fdem_plate_tensile_strength", "30e6", "-fdem_plate_fracture_energy", "inf"], ["-fdem_plate_fracture_energy inf"]),
    ("infinite joint penalty", TINY + ["-fdem_plate_joint_penalty", "inf"], ["-fdem_plate_joint_penalty inf"]),
    ("NaN shear strength", TINY + BREAKABLE + ["-fdem_plate_shear_strength", "nan"], ["-fdem_plate_shear_strength nan"]),
    ("infinite contact penalty", TINY + ["-fdem_contact", "-fdem_contact_penalty", "inf"], ["-fdem_contact_penalty inf"]),
    ("NaN probe coordinate", TINY + PROBE + ["nan,0.005"], ["-fdem_probe_P", "nan"]),
    # vectors with the wrong number of components, duplicate probes
    ("one-component gravity", TINY + ["-fdem_gravity", "9.81"], ["-fdem_gravity", "1 component", "exactly 2"]),
    ("3-component velocity in 2D", TINY + ["-fdem_plate_initial_velocity", "1,0,0"], ["-fdem_plate_initial_velocity", "3 component", "exactly 2"]),
    ("3-component probe in 2D", TINY + PROBE + ["0.005,0.005,0"], ["-fdem_probe_P", "exactly 2"]),
    ("1-component boundary velocity", TINY + ["-fdem_velocity_bc", "right", "-fdem_right_velocity", "1"], ["-fdem_right_velocity", "exactly 2"]),
    ("duplicate probe", TINY + ["-fdem_probes", "P,P", "-fdem_probe_P", "0.005,0.005"], ["-fdem_probes", "'P' twice"]),
    # meshes
    ("negative mesh size parameter", TINY + ["-fdem_mesh_parameters", "lc=-1"], ["tiny.geo", "mesh element size"]),
    ("unknown mesh parameter", TINY + ["-fdem_mesh_parameters", "lcc=1e-3"], ["-fdem_mesh_parameters", "lcc", "DefineConstant parameters: lc"]),
    ("mesh parameter not a number", TINY + ["-fdem_mesh_parameters", "lc=small"], ["-fdem_mesh_parameters lc=small"]),
    ("region name with a space, no material", ["-fdem_mesh", pane_geo] + RUN, ["Region 'glass_pane'", "-fdem_glass_pane_density"]),
    ("second-order triangles", ["-fdem_mesh", second_order_msh] + PLATE + RUN, ["order2.msh", "Triangle 6", "Mesh.ElementOrder = 1"]),
    ("empty mesh", ["-fdem_mesh", empty_msh] + PLATE + RUN, ["empty.msh", "no elements"]),
    ("garbage .msh", ["-fdem_mesh", garbage_msh] + PLATE + RUN, ["garbage.msh", "line 1"]),
    (".geo syntax error", ["-fdem_mesh", syntax_geo] + PLATE + RUN, ["syntax.geo", "line 2", "syntax error"]),
    # energy created by an unstable step: caught though small against the projectile's kinetic energy
    ("beam-short at 1.5 x the critical step", BEAM + ["-fdem_dt_fraction", "1.5", "-fdem_allow_unstable_dt", "-ts_max_time", "2e-5"],
     ["Energy balance broken", "energy that has changed form"]),
]
# PETSc's generic line for the error code, printed before the message
GENERIC = {"Missing or incorrect user input", "Argument out of range", "Invalid argument", "Unable to open file",
           "No support for this operation for this object type", "Object is in wrong state", "Error in external library"}


def first_error_line(text):
    for line in text.splitlines():
        m = re.match(r"\[\d+\]PETSC ERROR: (.*)", line)
        if m and not m.group(1).startswith("---") and m.group(1).strip() not in GENERIC:
            return m.group(1)
    return ""


def nan_in_outputs(out):
    """Files of the output directory that hold a NaN (CSV and XDMF as text, HDF5 datasets)."""
    bad = []
    for path in glob.glob(os.path.join(out, "**", "*"), recursive=True):
        if path.endswith(".h5"):
            import h5py
            import numpy as np
            found = []
            with h5py.File(path, "r") as f:
                f.visititems(lambda n, d: found.append(n) if isinstance(d, h5py.Dataset) and d.dtype.kind == "f" and not np.all(np.isfinite(d[()])) else None)
            bad += ["%s:%s" % (path, n) for n in found]
        elif path.endswith((".csv", ".xdmf")):
            with open(path) as f:
                if re.search(r"\bnan\b|\binf\b", f.read(), re.IGNORECASE):
                    bad.append(path)
    return bad


def listing():
    """What a run could litter: the repository root (its working directory), the scratch directory and their parent."""
    return {d: set(os.listdir(d)) for d in [T.ROOT, scratch, tempfile.tempdir]}


def run(args):
    before = listing()
    p, out = T.run(args, expect_ok=False, timeout=120)
    after = listing()
    stray = sorted("%s/%s" % (d, f) for d in before for f in after[d] - before[d] if os.path.join(d, f) != out)
    return p, out, stray


for name, args, needles in cases:
    try:
        p, out, stray = run(args)
    except subprocess.TimeoutExpired:
        T.check(False, "%s: hung (no answer in 120 s)" % name)
        continue
    text = p.stdout + p.stderr
    first = first_error_line(p.stderr)
    T.check(p.returncode > 0, "%s: exit code %d (non-zero, not a signal)" % (name, p.returncode))
    missing = [n for n in needles if n not in first]
    T.check(not missing, "%s: first error line names %s%s" % (name, needles, "" if not missing else " -- missing %s in: %r (output: %s)" % (missing, first, text[-800:])))
    T.check("Segmentation" not in text and "signal" not in text.lower() and "terminate called" not in text, "%s: no crash" % name)
    nan = nan_in_outputs(out)
    T.check(not nan and not stray, "%s: no NaN in the files written%s, nothing written outside the output directory%s" % (name, " (%s)" % nan if nan else "", " (%s)" % stray if stray else ""))

# Good input beside the bad: each runs to its end.
p, _, _ = run(TINY + ["-fdem_plate_initial_velocity", "0,0"])
T.check(p.returncode == 0, "a body at rest runs (its round-off energies do not trip the energy check): exit %d %s" % (p.returncode, first_error_line(p.stderr)))
p, _, _ = run(TINY + ["-ts_type", "rk", "-ts_max_steps", "20", "-fdem_progress_interval", "20"])
default = re.search(r"time step without -ts_dt: ([0-9.e+-]+) s", p.stdout)
taken = re.search(r"dt ([0-9.e+-]+) s", p.stdout)
T.check(p.returncode == 0 and default and taken and abs(float(taken.group(1)) / float(default.group(1)) - 1) < 2e-3,
        "-ts_type rk runs at the default step (no adaptivity unless -ts_adapt_type): step %s s, default %s s" %
        (taken.group(1) if taken else "-", default.group(1) if default else "-"))
p, out, _ = run(["-fdem_mesh", pane_geo] + [o.replace("plate", "glass_pane") for o in PLATE] + ["-fdem_clamp", "left_edge"] + RUN)
T.check(p.returncode == 0 and os.path.exists(out + "/history.csv") and "region glass_pane" in p.stdout,
        "physical names \"glass pane\" and \"left edge\" are kept whole and spelt -fdem_glass_pane_*, -fdem_clamp left_edge")
p, _, _ = run(TINY + ["-ts_dtt", "1e-9", "-fdem_allow_unused_options"])
T.check(p.returncode == 0 and "-ts_dtt" in p.stdout, "-fdem_allow_unused_options: a misspelt option is a warning, the run goes on")
p, out, _ = run(BEAM + ["-ts_max_time", "2e-5"])
h = T.csv(out + "/history.csv")
T.check(p.returncode == 0 and h["time"][-1] >= 2e-5 * (1 - 1e-9), "beam-short at its default step runs its 20 us (error %.2e of the initial energy)" %
        (abs(h["total_energy"] - h["total_energy"][0]).max() / h["total_energy"][0]))
# Options read only after the start (-log_view, -options_left) are not unused; every example starts
# (the options files of tests/integration start in the tests that run them; examples/embed's are
# a host program's, prefixed -host_, and test_embed runs them).
# A variant without its own mesh (e.g. laminated-beam-delamination.opts) is run after its
# folder's base file, as its header says. The meshes are coarsened 4x, laminated-beam's
# only 2x: at 4x its glass joints (4.4 mm) would store more than Gf (10 N/m at ft 100 MPa)
# before the peak with the example's penalty, which impact refuses (decision 4).
for opts in sorted(glob.glob(os.path.join(T.ROOT, "examples", "*", "*.opts"))):
    folder = os.path.basename(os.path.dirname(opts))
    if folder == "embed":
        continue
    base = os.path.join(os.path.dirname(opts), folder + ".opts")
    files = ["-options_file", opts]
    if opts != base and "-fdem_mesh " not in open(opts).read():
        files = ["-options_file", base] + files
    factor = "2" if folder == "laminated-beam" else "4"
    p, _, _ = run(files + ["-ts_max_steps", "0", "-fdem_mesh_size_factor", factor, "-fdem_write_fields", "0", "-log_view", "-options_left"])
    T.check(p.returncode == 0 and "There are no unused options" in p.stdout, "%s starts with -log_view -options_left (exit %d%s)" %
            (os.path.relpath(opts, T.ROOT), p.returncode, ": " + first_error_line(p.stderr) if p.returncode else ""))
T.finish()
