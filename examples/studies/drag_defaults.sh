#!/usr/bin/env bash
# The study behind the cell-drag defaults (physics.md "Box dynamics"; docs/stress_control.md).
# N = 1000 spheres, mu_s = 1, the default protocol otherwise, seeds 1-3:
#  - compaction: volumetric drag 5e-4 ... 5e-3 (shear drag 2e-3), tau_a/p_a = 0.2, to t = 2500;
#  - shear: shear drag 0 ... 2e-3 (volumetric drag 2e-3) at tau_a/p_a = 0.2 (below the flow-arrest
#    transition: should arrest) and 0.5 (above it: should flow), to t = 10000;
#  - both again with contact.affine_velocity = true and no shear drag.
# Runs one simulation at a time (so that the other core stays free) and tabulates with
# python/drag_defaults.py. Usage: examples/studies/drag_defaults.sh [OUT_DIR [FLOWARREST]]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out=${1:-$repo/runs/drag_defaults}
fa=${2:-$repo/build/app/flowarrest}
mkdir -p "$out"
run() {  # name, then --set arguments
  local name=$1
  shift
  [[ -f $out/$name/summary.json ]] && return 0
  "$fa" run "$repo/examples/default.toml" --out "$out/$name" --force --quiet --set system.n=1000 \
    --set run.snapshot_interval=0 --set run.checkpoint_interval=0 "$@"
}
for seed in 1 2 3; do
  for volumetric in 5e-4 1e-3 2e-3 5e-3; do
    run "compaction_v${volumetric}_seed${seed}" --set system.seed=$seed \
      --set cell.volumetric_drag=$volumetric --set cell.shear_drag=2e-3 --set run.t_max=2500 \
      --set arrest.hold_time=1e9
  done
done
for seed in 1 2 3; do
  for shear in 2e-3 2e-4 2e-5 0; do
    for ratio in 0.2 0.5; do
      run "shear_s${shear}_t${ratio}_seed${seed}" --set system.seed=$seed \
        --set cell.volumetric_drag=2e-3 --set cell.shear_drag=$shear --set stress.tau_ratio=$ratio \
        --set run.t_max=10000
    done
  done
done
# More seeds for the volumetric drags near the choice.
for seed in 4 5 6 7 8; do
  for volumetric in 2e-3 3e-3 5e-3; do
    run "compaction_v${volumetric}_seed${seed}" --set system.seed=$seed \
      --set cell.volumetric_drag=$volumetric --set cell.shear_drag=2e-3 --set run.t_max=2500 \
      --set arrest.hold_time=1e9
  done
done
# Closer to the transition (tau_a/p_a = 0.4), and the kinetic share without shear drag.
for shear in 0 2e-3; do
  run "shear_s${shear}_t0.4_seed1" --set system.seed=1 --set cell.volumetric_drag=2e-3 \
    --set cell.shear_drag=$shear --set stress.tau_ratio=0.4 --set run.t_max=10000
done
run "kinetic_shear_s0_t0.5_seed1" --set system.seed=1 --set cell.volumetric_drag=2e-3 \
  --set cell.shear_drag=0 --set stress.tau_ratio=0.5 --set run.t_max=10000
# The same with contact.affine_velocity = true (contacts damp the cell's motion too).
for seed in 1 2 3; do
  for volumetric in 5e-4 2e-3; do
    run "affine_compaction_v${volumetric}_seed${seed}" --set system.seed=$seed \
      --set contact.affine_velocity=true --set cell.volumetric_drag=$volumetric \
      --set cell.shear_drag=0 --set run.t_max=2500 --set arrest.hold_time=1e9
  done
done
for seed in 1 2 3; do
  for ratio in 0.2 0.5; do
    run "affine_shear_s0_t${ratio}_seed${seed}" --set system.seed=$seed \
      --set contact.affine_velocity=true --set cell.volumetric_drag=2e-3 --set cell.shear_drag=0 \
      --set stress.tau_ratio=$ratio --set run.t_max=10000
  done
done
/usr/bin/python3 "$repo/python/drag_defaults.py" "$out"
