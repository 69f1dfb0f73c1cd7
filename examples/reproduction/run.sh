#!/usr/bin/env bash
# The paper's Fig. 6 arrest ensembles at N = 1000 (docs/reproduction.md), with the paper's set-up
# and with the engine's defaults, then at N = 3000 with the paper's set-up, as resumable
# ensembles, then their statistics and figures
# (ensemble.csv, stats.json, stats.md and the PNGs, beside the runs in RUNS_DIR/<ensemble>/).
# Usage: examples/reproduction/run.sh [-j K] [--limit N] [--only PATTERN] [RUNS_DIR]
#   --limit: the first N runs of each sweep this time; --only: the ensembles whose name matches
#   the shell pattern (e.g. '*n3000*'); RUNS_DIR: studies/reproduction by default, kept in the
#   repository without the runs' bulky files, see .gitignore, so that a fresh clone goes on
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
jobs=() only='*'
while [ "${1:-}" = "-j" ] || [ "${1:-}" = "--limit" ] || [ "${1:-}" = "--only" ]; do
  if [ "$1" = "--only" ]; then only=$2; else jobs+=("$1" "$2"); fi
  shift 2
done
out=${1:-$repo/studies/reproduction}
fa=${FLOWARREST:-$repo/build/app/flowarrest}
for setup in paper defaults paper_n3000; do
  for mu in 1 0.001; do
    name=fig6_${setup}_mu$mu
    # shellcheck disable=SC2254
    case $name in $only) ;; *) continue ;; esac
    "$fa" ensemble "$here/$name.toml" --out "$out/$name" "${jobs[@]}"
    "$fa" stats "$out/$name" > /dev/null
  done
done
