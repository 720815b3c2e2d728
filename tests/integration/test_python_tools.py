#!/usr/bin/python3
"""Smoke test of python-tools on a small real run (bar-spall, through
fracture, with probes): python-tools/test_tools.py runs every tool on the
output and asserts the numbers they report (broken joints drawn = broken
joints in fields.h5 = history.csv, PNGs valid and non-blank)."""
import subprocess
import sys
import fdemtest as T

_, out = T.run(["-options_file", "examples/bar-spall/bar-spall.opts", "-fdem_progress_interval", "0",
                "-fdem_probes", "A,B", "-fdem_probe_A", "0.0,0.001", "-fdem_probe_B", "0.02,0.001"])
p = subprocess.run(["/usr/bin/python3", T.ROOT + "/python-tools/test_tools.py", out], capture_output=True, text=True, timeout=600)
sys.stdout.write(p.stdout[-6000:] + p.stderr[-3000:])
T.check(p.returncode == 0, "python-tools/test_tools.py on a bar-spall run (exit %d)" % p.returncode)
T.finish()
