#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the paper's scenario as separate processes
# over DDS on this machine (herd_launch: world, attacker, one process per defender), records it
# (MCAP with a Foxglove scene), plots it and writes an animation.
#   tools/demo.sh [OUT_DIR]        (HERDING_DOMAIN picks the DDS domain, default 0)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
herding_install_packages
herding_build
OUT="${1:-$HERDING_ROOT/out/paper}"
SCENARIO="$HERDING_ROOT/scenarios/paper.yaml"
status=0
mkdir -p "$OUT"
"$HERDING_BUILD/bin/herd_launch" "$SCENARIO" --domain "${HERDING_DOMAIN:-0}" --out "$OUT" --record "$OUT/run.mcap" || status=$?
if [ -f "$OUT/trajectory.csv" ]; then
  /usr/bin/python3 "$HERDING_ROOT/tools/plot.py" "$OUT" --scenario "$SCENARIO" --bin "$HERDING_BUILD/bin" --animate
  echo "demo: run folder $OUT (summary.json, trajectory.csv)"
  echo "demo: plots $OUT/trajectories.png $OUT/safety.png $OUT/field.png"
  echo "demo: animation $OUT/run.gif (10x real time)"
  echo "demo: recording $OUT/run.mcap: open it in Foxglove (or Lichtblick), add a 3D panel, tick /scene"
fi
exit $status
