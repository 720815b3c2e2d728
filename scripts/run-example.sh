#!/usr/bin/env bash
# Sets up (Debian packages), builds, runs a small example and draws its pictures.
#   scripts/run-example.sh [EXAMPLE]     EXAMPLE: a folder of examples/ (default bar-spall)
set -euo pipefail
cd "$(dirname "$0")/.."
example=${1:-beam-short}
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target impact
out=output/$example
./build/impact -options_file "examples/$example/$example.opts" -fdem_output_dir "$out"
if [ -f "examples/$example/pictures.sh" ]; then
  bash "examples/$example/pictures.sh" "$out"
else
  /usr/bin/python3 python-tools/plot_history.py "$out"
  [ -f "$out/probes.csv" ] && /usr/bin/python3 python-tools/plot_probes.py "$out"
  /usr/bin/python3 python-tools/render_cracks.py "$out"
fi
echo "Output of $example: $out/ (history.csv, fields.xdmf for ParaView) and pictures $out/*.png"
