#!/usr/bin/python3
"""3D contact across ranks (decisions 13, 29): the frictionless collision of
two steel cubes (tests/integration/two_blocks_3d.opts, 760 tetrahedra) to 10 us
(through the impact: contact from 4 to 8.5 us) at 2 ranks, the simple
partition cutting both cubes, against the serial run: history.csv (energies,
contact energy, the exact sums of the pair-force columns, decision 24) and
probes.csv byte-identical, as in 2D (run.test_mpi_contact); the halo is not
empty (the ranks did exchange elements: the 3D records, 37 reals, went through
the search and the refresh). And a restart from the serial run's checkpoint
at 6 us, in contact (the contact tables of 3D width: keys 3, search
coordinates 12, touching pairs 6 per row), continues it bit for bit: every
history row after the restart is the uninterrupted run's."""
import re

import fdemtest as T
from fdemtest import SIMPLE, same_bytes

ARGS = ["-options_file", "tests/integration/two_blocks_3d.opts", "-ts_dt", "1e-8", "-ts_max_time", "1e-5", "-fdem_history_interval", "1",
        "-fdem_checkpoint_interval", "6e-6", "-fdem_probes", "L,R", "-fdem_probe_L", "-0.005,0.005,0.005", "-fdem_probe_R", "0.005,0.005,0.005"]
_, serial = T.run(ARGS)
p, par = T.run(ARGS + SIMPLE, ranks=2)
h = T.csv(serial + "/history.csv")
T.check(h["contact"].max() > 0, "the cubes touched (peak contact energy %.3g J)" % h["contact"].max())
T.check(same_bytes(serial + "/history.csv", par + "/history.csv"), "2 ranks: history.csv bit-identical to serial (%d rows, %d columns)" % (len(h), len(h.dtype.names)))
T.check(same_bytes(serial + "/probes.csv", par + "/probes.csv"), "2 ranks: probes.csv bit-identical to serial")
m = re.search(r"contact across 2 ranks, per evaluation: (\d+) active elements owned, (\d+) received as halo", p.stdout)
T.check(m is not None and int(m[2]) > 0, "2 ranks: %s active elements owned, %s received as halo per evaluation" % (m[1], m[2]) if m else "2 ranks: the contact summary line")
ck = T.checkpoints(serial)
T.check(len(ck) == 1, "serial checkpoint %s" % " ".join(ck))
_, rest = T.run(ARGS + ["-fdem_restart", serial + "/" + ck[0]])
full = open(serial + "/history.csv").read().splitlines()
tail = open(rest + "/history.csv").read().splitlines()[1:]
T.check(len(tail) > 100 and tail == full[-len(tail):], "restart at 6 us: its %d history rows are the uninterrupted run's, bit for bit" % len(tail))
T.finish()
