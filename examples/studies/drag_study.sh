#!/usr/bin/env bash
# First look at the cell drag (physics.md "Box dynamics"): runs the default protocol for N = 1000
# (one seed) to t = 4000 for a grid of volumetric / shear drag rates at tau_a/p_a = 0.2 (arrests
# at mu_s = 1) and 0.6 (flows), two runs at a time, and tabulates with python/drag_study.py:
# whether compaction is monotonic (largest drop of phi below its running maximum), when phi
# reaches 0.55, and late-time (t > 2000) means of phi, the packing's contact mu, the drag's share
# of the xy stress and gamma_dot. Usage: examples/studies/drag_study.sh [OUT_DIR]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out=${1:-$repo/runs/drag_study}
fa=$repo/build/app/flowarrest
mkdir -p "$out"
grid=("2e-2 2e-2" "2e-3 2e-3" "2e-4 2e-4" "2e-3 0" "2e-3 2e-4" "2e-3 2e-5")
for pair in "${grid[@]}"; do
  read -r volumetric shear <<<"$pair"
  for ratio in 0.2 0.6; do
    "$fa" run "$repo/examples/default.toml" --out "$out/v${volumetric}_s${shear}_t${ratio}" --force --quiet \
      --set system.n=1000 --set cell.volumetric_drag="$volumetric" --set cell.shear_drag="$shear" \
      --set stress.tau_ratio="$ratio" --set run.t_max=4000 --set arrest.hold_time=100000 &
  done
  wait
done
/usr/bin/python3 "$repo/python/drag_study.py" "$out"
