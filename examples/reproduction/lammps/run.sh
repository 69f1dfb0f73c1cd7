#!/usr/bin/env bash
# LAMMPS beside flowarrest on the paper's Fig. 6 conditions (docs/reproduction.md): for each
# friction (mu_s = 1 at tau_a/p_a = 0.351, mu_s = 0.001 at 0.119) and each seed, the same
# starting state as flowarrest's run of that seed (written by flowarrest: N = 1000 spheres at
# phi = 0.05, after one step), run by Debian's `lmp` with the paper's set-up (in.arrest) until
# the paper's t_c is confirmed over 200 tau0 or t = 40000; then python/lammps_arrest.py writes
# each run's summary.json and the table beside flowarrest's runs of the same seeds.
# Resumable: a seed whose summary.json exists is skipped (a cut-off LAMMPS run starts again).
# Usage: examples/reproduction/lammps/run.sh [--seeds K] [--mu-s MU] [--t-max T] [OUT]
#   (default: seeds 1-3 of both frictions; --mu-s 1 or 0.001: that friction only; --t-max: the
#   runs' t_max, default 40000, flowarrest's ensembles run to 1e5; OUT =
#   studies/reproduction/lammps; FLOWARREST, LMP name the executables)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../../.." && pwd)
seeds=3 only= t_max=40000
while [[ ${1:-} == --seeds || ${1:-} == --mu-s || ${1:-} == --t-max ]]; do
  [[ $# -ge 2 ]] || { echo "run.sh: $1 needs a value" >&2; exit 2; }
  case $1 in
    --seeds) seeds=$2 ;;
    --mu-s) only=$2 ;;
    --t-max)
      [[ $2 =~ ^[0-9]+$ && $2 -gt 0 ]] || { echo "run.sh: --t-max must be a positive whole number of tau0, got '$2'" >&2; exit 2; }
      t_max=$2 ;;
  esac
  shift 2
done
out=${1:-$repo/studies/reproduction/lammps}
fa=${FLOWARREST:-$repo/build/app/flowarrest}
lmp=${LMP:-lmp}
command -v "$lmp" >/dev/null || { echo "run.sh: no LAMMPS executable '$lmp' (apt-get install lammps)" >&2; exit 2; }
p_a=1e-4 interval=5 hold=200 threshold=1e-9 dt=0.02
block_steps=$(awk -v i=$interval -v d=$dt 'BEGIN { printf "%d", i / d + 0.5 }')
blocks=$(awk -v t=$t_max -v i=$interval 'BEGIN { printf "%d", t / i + 0.5 }')
hold_blocks=$(awk -v h=$hold -v i=$interval 'BEGIN { printf "%d", h / i + 0.5 }')

for condition in "1 0.351" "0.001 0.119"; do
  read -r mu ratio <<<"$condition"
  [[ -n $only && $only != "$mu" ]] && continue
  for ((seed = 1; seed <= seeds; ++seed)); do
    dir=$out/mu_s=$mu/seed=$(printf %04d "$seed")
    [[ -f $dir/summary.json ]] && continue
    rm -rf "$dir" && mkdir -p "$dir"
    "$fa" run "$repo/examples/paper/paper_setup.toml" --set system.seed="$seed" \
      --set contact.mu_s="$mu" --set stress.tau_ratio="$ratio" --set run.t_max=$dt \
      --set run.output_interval=$dt --out "$dir/start" -q
    cp "$dir/start/final.data" "$dir/start.data" && rm -rf "$dir/start"
    pxy=$(awk -v p=$p_a -v r="$ratio" 'BEGIN { printf "%.10g", -p * r }')
    echo "LAMMPS mu_s=$mu tau_a/p_a=$ratio seed $seed -> $dir"
    start=$(date +%s.%N)
    (cd "$dir" && "$lmp" -in "$here/in.arrest" -var data start.data -var mu "$mu" -var pa $p_a \
      -var pxy "$pxy" -var block_steps "$block_steps" -var blocks "$blocks" \
      -var hold_blocks "$hold_blocks" -var threshold $threshold -log log.lammps -screen none)
    wall=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }')
    /usr/bin/python3 "$repo/python/lammps_arrest.py" run "$dir" --mu-s "$mu" --tau-ratio "$ratio" \
      --seed "$seed" --interval $interval --hold $hold --threshold $threshold --dt $dt \
      --t-max $t_max --wall-seconds "$wall"
  done
done
/usr/bin/python3 "$repo/python/lammps_arrest.py" table "$out" --flowarrest "$repo/studies/reproduction"
