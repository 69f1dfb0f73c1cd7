#!/usr/bin/env bash
# One trajectory in both engines (docs/reproduction.md "LAMMPS beside it"): from the state of a
# LAMMPS data file (e.g. a run's final.data), flowarrest and LAMMPS run the paper's set-up at
# mu_s = 1, tau_a/p_a = 0.351 (or --mu-s MU --tau-ratio R, non-negative numbers) for T tau0 with
# the same cell mass (flowarrest's omega_g set to LAMMPS' W = (N + 1) Pdamp^2; --default-mass
# keeps physics.md's W = N / omega_g^2), and the cells are compared every 0.5 tau0: how far apart
# they are, and when round-off has grown into the chaos of the flow.
# Usage: examples/reproduction/lammps/diverge.sh [--default-mass] [--mu-s MU] [--tau-ratio R]
#   STATE.data [T]  (default T 300)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../../.." && pwd)
fa=${FLOWARREST:-$repo/build/app/flowarrest}
lmp=${LMP:-lmp}
usage="usage: diverge.sh [--default-mass] [--mu-s MU] [--tau-ratio R] STATE.data [T]"
number() { [[ $2 =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]] || { echo "diverge.sh: $1 must be a number, got '$2'; $usage" >&2; exit 2; }; }
matched=1 mu=1 ratio=0.351
while [[ ${1:-} == --* ]]; do
  case $1 in
    --default-mass) matched=0; shift ;;
    --mu-s | --tau-ratio)
      [[ $# -ge 2 ]] || { echo "diverge.sh: $1 needs a value; $usage" >&2; exit 2; }
      number "$1" "$2"
      if [[ $1 == --mu-s ]]; then mu=$2; else ratio=$2; fi
      shift 2 ;;
    *) echo "diverge.sh: unknown option '$1'; $usage" >&2; exit 2 ;;
  esac
done
[[ -n ${1:-} ]] || { echo "$usage" >&2; exit 2; }
state=$(realpath "$1")
t_max=${2:-300}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
n=$(awk '$2 == "atoms" { print $1; exit }' "$state")
mass=()
if ((matched)); then
  mass=(--set "cell.omega_g=$(/usr/bin/python3 -c "import math; print(repr(math.sqrt($n / (($n + 1) * 100.0))))")")
fi
"$fa" run "$repo/examples/paper/paper_setup.toml" --set initial.source=data \
  --set initial.file="$state" --set run.t_max="$t_max" --set run.output_interval=0.5 \
  --set run.stop_at_arrest=false --set contact.mu_s="$mu" --set stress.tau_ratio="$ratio" \
  "${mass[@]}" --out "$work/fa" -q
blocks=$(awk -v t="$t_max" 'BEGIN { printf "%d", t / 0.5 + 0.5 }')
(cd "$work" && "$lmp" -in "$here/in.arrest" -var data "$state" -var mu "$mu" -var pa 1e-4 \
  -var pxy "$(awk -v r="$ratio" 'BEGIN { printf "%.10g", -1e-4 * r }')" -var block_steps 25 -var blocks "$blocks" -var hold_blocks 1000000000 \
  -var threshold 1e-9 -log log.lammps -screen none)
/usr/bin/python3 - "$work" <<'PY'
import sys
import numpy as np
import pandas as pd
work = sys.argv[1]
lmp = np.array([[float(w) for w in line.split()] for line in open(f"{work}/series.txt")
                if not line.startswith("#")])
fa = pd.read_csv(f"{work}/fa/timeseries.csv", comment="#").set_index("step")
print(f"{'t':>7} {'|d lx| / lx':>12} {'|d xy|':>10} {'|d lz| / lz':>12}   (flowarrest's time series: 10 digits)")
for row in lmp[:: max(1, len(lmp) // 30)]:
    step = int(row[0])
    if step not in fa.index:
        continue
    f = fa.loc[step]
    print(f"{step * 0.02:7.1f} {abs(row[1] - f.lx) / f.lx:12.1e} {abs(row[4] - f.xy):10.1e} "
          f"{abs(row[3] - f.lz) / f.lz:12.1e}")
PY
