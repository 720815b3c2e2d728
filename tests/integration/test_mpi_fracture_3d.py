#!/usr/bin/python3
"""3D fracture across ranks (issue 13 item 7): C6 on the paper's mesh
(examples/plate-bullet/plate-bullet.opts: 5,128 tetrahedra, 7,244 triangular
joints) with the bullet at 10 m/s instead of 1.98 (so that joints break early:
the first at 17.5 us), the gap closed to 1 um, to 25 us, serial and at 2 ranks.
The rule of 2D holds in 3D past fracture: history.csv and probes.csv are
byte-identical (every energy, the broken and damaged joint counts, the probe
values: the joints' damage and the contact pairs are decided and summed in the
same order whatever the partition, decisions 9, 13, 24, 29).
At 2 ranks the simple partitioner, as in the other MPI tests (PTScotch's
partition may cut the shared-node bullet differently from run to run).
Measured: 9 joints broken at all three points and 369 damaged at 25 us;
40 s for both runs on the loaded machine."""
import fdemtest as T
from fdemtest import SIMPLE, same_bytes

ARGS = ["-options_file", "examples/plate-bullet/plate-bullet.opts", "-fdem_mesh_parameters", "gap=1e-6",
        "-fdem_bullet_initial_velocity", "0,0,-10", "-ts_max_time", "2.5e-5", "-fdem_write_fields", "0",
        "-fdem_history_interval", "100", "-fdem_progress_interval", "0"]
_, serial = T.run(ARGS)
_, par = T.run(ARGS + SIMPLE, ranks=2)
h = T.csv(serial + "/history.csv")
T.check(h["broken_joints"][-1] > 0, "joints broke: %d broken at all points, %d damaged at %.0f us"
        % (h["broken_joints"][-1], h["damaged_joints"][-1], 1e6 * h["time"][-1]))
T.check(same_bytes(serial + "/history.csv", par + "/history.csv"), "2 ranks: history.csv bit-identical to serial past fracture (%d rows)" % len(h))
T.check(same_bytes(serial + "/probes.csv", par + "/probes.csv"), "2 ranks: probes.csv bit-identical to serial")
T.finish()
