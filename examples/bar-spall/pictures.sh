#!/usr/bin/env bash
# Pictures of a bar-spall run: energies, and the crack opening at 2, 3 and 8 us
# (displacements magnified 200 times).
set -euo pipefail
out=${1:-output/bar-spall}
here=$(cd "$(dirname "$0")/../.." && pwd)
/usr/bin/python3 "$here/python-tools/plot_history.py" "$out"
/usr/bin/python3 "$here/python-tools/render_cracks.py" "$out" --times 2e-6,3e-6,8e-6 --scale 200
