"""Shared helpers of the whole-run tests: run `impact`, read its CSV/HDF5 output,
report checks. Each test script prints one line per check and exits non-zero
if any check fails."""
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
IMPACT = os.environ.get("FDEM_IMPACT", os.path.join(ROOT, "build", "impact"))
MPIEXEC = os.environ.get("FDEM_MPIEXEC", "mpiexec")
_failures = []
_temporary = []  # output directories made here: removed by finish() when every check passed


def temporary_dir():
    """A scratch directory, removed by finish() when every check passed."""
    d = tempfile.mkdtemp(prefix="fdem-")
    _temporary.append(d)
    return d


# The 3D twin of examples/bar-spall (tests/integration/meshes/bar-spall-3d.geo, a slot-notched
# bar 20 x 2 x 1 mm): the example's options with three-component vectors. Crack area
# (H - a) B = 1.6 mm x 1 mm.
BAR_SPALL_3D = ["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_mesh", "tests/integration/meshes/bar-spall-3d.geo",
                "-fdem_bar_initial_velocity", "-1,0,0", "-fdem_bar_initial_velocity_gradient", "100,0,0,0,0,0,0,0,0",
                "-fdem_left_velocity", "-1,0,0", "-fdem_right_velocity", "1,0,0"]
BAR_SPALL_3D_CRACK_AREA = 1.6e-3 * 1e-3


def run(args, out=None, ranks=1, expect_ok=True, timeout=900):
    """Run impact from the repository root; returns (CompletedProcess, output dir)."""
    if out is None:
        out = temporary_dir()
    cmd = [IMPACT] + list(args) + ["-fdem_output_dir", out]
    if ranks > 1:
        cmd = [MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-n", str(ranks)] + cmd
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    if expect_ok and p.returncode != 0:
        sys.stdout.write(p.stdout[-4000:] + p.stderr[-4000:])
        raise SystemExit("FAIL: impact exited with %d: %s" % (p.returncode, " ".join(cmd)))
    return p, out


def csv(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def check(ok, what):
    print(("PASS: " if ok else "FAIL: ") + what)
    if not ok:
        _failures.append(what)
    return ok


def finish():
    if _failures:
        print("%d check(s) failed; output kept in %s" % (len(_failures), " ".join(_temporary)))
        sys.exit(1)
    if not os.environ.get("FDEM_KEEP_OUTPUT"):
        for d in _temporary:
            shutil.rmtree(d, ignore_errors=True)
    print("all checks passed")


def modal_frequency(t, v, shape, weights):
    """Frequency of a free vibration started in one mode. v: probe velocities (one column
    per probe), shape: the mode at the probes, weights: quadrature weights. The modal
    velocity q = sum(v shape w) / sum(shape^2 w) (the projection filters the other modes)
    first vanishes at a quarter period."""
    q = (v * shape * weights).sum(1) / (shape * shape * weights).sum()
    j = int(np.argmax(q < 0))
    if j == 0:
        raise SystemExit("FAIL: the modal velocity did not change sign: run longer")
    tz = t[j - 1] + (t[j] - t[j - 1]) * q[j - 1] / (q[j - 1] - q[j])
    return 1.0 / (4 * tz)


def last_step_joints(out):
    """Damaged joints of the last output step: (segments (n,2,2), damage (n,))."""
    import h5py
    with h5py.File(os.path.join(out, "fields.h5"), "r") as f:
        steps = sorted(f["steps"].keys())
        g = f["steps"][steps[-1]]
        if "joints" not in g:
            return np.zeros((0, 2, 2)), np.zeros(0)
        return g["joints/coordinates"][:].reshape(-1, 2, 2), g["joints/damage"][:].ravel()


# A deterministic partition at 2 ranks (PTScotch's vary between runs, which changes the
# global energy sums in their last digit): for byte-for-byte comparisons across runs.
SIMPLE = ["-petscpartitioner_type", "simple"]


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def rows(path):
    """Data rows of a CSV file with a header line."""
    with open(path) as f:
        return sum(1 for _ in f) - 1


def checkpoints(out):
    """The checkpoint files of an output directory, oldest first."""
    return sorted(n for n in os.listdir(out) if n.startswith("checkpoint_") and n.endswith(".h5"))
