#!/usr/bin/env bash
# The paper's Fig. 2 scenarios (docs/reproduction.md): one seed at N = 1000 and 3000 for
# mu_s = 0.001 at tau_a/p_a = 0.019, 0.119, 0.137 and mu_s = 1 at 0.348, 0.351, 0.357, with the
# paper's set-up, as resumable ensembles; then the Fig. 2 and Figs. 3-4 panels and a table
# (python/fig2_panels.py) in RUNS_DIR/fig2_mu<mu_s>/. With --n10000, then also one seed of each
# friction at N = 10^4 (mu_s = 0.001 at 0.119, mu_s = 1 at 0.351; fig2_n10000_mu*.toml, some
# hours of machine time) in RUNS_DIR/fig2_n10000_mu<mu_s>/.
# Usage: examples/reproduction/fig2.sh [-j K] [--n10000] [RUNS_DIR]
#   (default RUNS_DIR: studies/reproduction)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
usage="usage: examples/reproduction/fig2.sh [-j K] [--n10000] [RUNS_DIR]"
jobs=() large=0 out=
while [[ $# -gt 0 ]]; do
  case $1 in
    -j) [[ $# -ge 2 ]] || { echo "$usage" >&2; exit 2; }; jobs=(-j "$2"); shift 2 ;;
    --n10000) large=1; shift ;;
    -*) echo "fig2.sh: unknown option '$1'; $usage" >&2; exit 2 ;;
    *) [[ -z $out ]] || { echo "fig2.sh: one RUNS_DIR only; $usage" >&2; exit 2; }; out=$1; shift ;;
  esac
done
out=${out:-$repo/studies/reproduction}
fa=${FLOWARREST:-$repo/build/app/flowarrest}
for mu in 1 0.001; do
  "$fa" ensemble "$here/fig2_mu$mu.toml" --out "$out/fig2_mu$mu" "${jobs[@]}"
  /usr/bin/python3 "$repo/python/fig2_panels.py" "$out/fig2_mu$mu" > /dev/null
done
if ((large)); then
  for mu in 0.001 1; do
    "$fa" ensemble "$here/fig2_n10000_mu$mu.toml" --out "$out/fig2_n10000_mu$mu" "${jobs[@]}"
    /usr/bin/python3 "$repo/python/fig2_panels.py" "$out/fig2_n10000_mu$mu" > /dev/null
  done
fi
