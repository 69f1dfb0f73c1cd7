#!/usr/bin/env bash
# The arrest study of docs/arrest.md: the sweeps study_mu1.toml and study_mu0.001.toml as
# ensembles (resumable: started again, it goes on where it stopped), then their statistics and
# the study's tables (python/arrest_study.py), copied as small files into docs/figures/arrest/;
# then the cell's mass (study_cell_mass.toml, into CELL_MASS_DIR, default studies/cell_mass).
# Usage: examples/studies/arrest/run.sh [-j K] [--limit N] [RUNS_DIR] (--limit: the first N runs
# of each sweep this time)   (default RUNS_DIR: studies/arrest, kept in the
# repository without the runs' bulky files, see .gitignore, so that a fresh clone goes on)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../../.." && pwd)
jobs=()
while [ "${1:-}" = "-j" ] || [ "${1:-}" = "--limit" ]; do jobs+=("$1" "$2"); shift 2; done
out=${1:-$repo/studies/arrest}
fa=${FLOWARREST:-$repo/build/app/flowarrest}
for mu in 1 0.001; do
  "$fa" ensemble "$here/study_mu$mu.toml" --out "$out/mu$mu" "${jobs[@]}"
  "$fa" stats "$out/mu$mu" --no-figures > /dev/null
done
/usr/bin/python3 "$repo/python/arrest_study.py" "$out" --out "$repo/docs/figures/arrest"
cell_mass=${CELL_MASS_DIR:-$repo/studies/cell_mass}
"$fa" ensemble "$here/study_cell_mass.toml" --out "$cell_mass" "${jobs[@]}"
"$fa" stats "$cell_mass" --no-figures > /dev/null
