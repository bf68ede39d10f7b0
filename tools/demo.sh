#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the paper's scenario and plots it.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
herding_install_packages
herding_build
OUT="${1:-$HERDING_ROOT/out/paper}"
SCENARIO="$HERDING_ROOT/scenarios/paper.yaml"
status=0
"$HERDING_BUILD/bin/herd_sim" "$SCENARIO" --out "$OUT" || status=$?
/usr/bin/python3 "$HERDING_ROOT/tools/plot.py" "$OUT" --scenario "$SCENARIO" \
  --bin "$HERDING_BUILD/bin"
echo "demo: run folder $OUT (summary.json, trajectory.csv)"
echo "demo: plots $OUT/trajectories.png $OUT/safety.png $OUT/field.png"
exit $status
