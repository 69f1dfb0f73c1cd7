#!/usr/bin/env bash
# The paper's Fig. 6 arrest ensembles (docs/reproduction.md), as resumable ensembles, then their
# statistics and figures (ensemble.csv, stats.json, stats.md and the PNGs, beside the runs in
# RUNS_DIR/<ensemble>/): at N = 1000 with the paper's set-up and with the engine's defaults, at
# N = 3000 with both, and, only when --only names them, at the paper's N = 10^4 (hours per run).
# Usage: examples/reproduction/run.sh [-j K] [--limit N] [--only PATTERN] [RUNS_DIR]
#   --limit: the first N runs of each sweep this time; --only: the ensembles whose name matches
#   the shell pattern (e.g. '*n3000*'; 'fig6_paper_n10000*' for the N = 10^4 ones); RUNS_DIR:
#   studies/reproduction by default, kept in the repository without the runs' bulky files, see
#   .gitignore, so that a fresh clone goes on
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
for setup in paper defaults paper_n3000 defaults_n3000 paper_n10000; do
  for mu in 1 0.001; do
    name=fig6_${setup}_mu$mu
    # shellcheck disable=SC2254
    case $name in $only) ;; *) continue ;; esac
    # The N = 10^4 ensembles are days of machine time: run only when the pattern names n10000.
    [[ $setup == paper_n10000 && $only != *n10000* ]] && continue
    # Exit status 1: some runs failed or are lost (docs/ensemble.md), the others are done; the
    # statistics and the other ensembles go on. Anything else (a stop, bad input) ends here.
    status=0
    "$fa" ensemble "$here/$name.toml" --out "$out/$name" "${jobs[@]}" || status=$?
    ((status <= 1)) || exit "$status"
    "$fa" stats "$out/$name" > /dev/null
  done
done
