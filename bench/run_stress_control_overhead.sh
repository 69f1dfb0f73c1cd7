#!/usr/bin/env bash
# Cost of the stress-controlled cell: the same dense packing run by flowarrest_bench in its fixed
# cell and under stress control (fix nph/sphere semantics), alternately, R times each. Prints the
# medians in ns per particle-step and their ratio; last line "stress_control_overhead N=...: X%".
# Uses the dense data files of run_benchmark.sh (bench/data/), making the one it needs if absent.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
n=${1:-10000}
repeats=${2:-5}
steps=${3:-2000}
build_dir=${BUILD_DIR:-$repo/build}
data_dir=${DATA_DIR:-$repo/bench/data}

cmake --build "$build_dir" -j2 --target flowarrest_make_dense flowarrest_bench >/dev/null
data="$data_dir/dense_N${n}_seed1_phi0.6_mu1.data"
mkdir -p "$data_dir"
[[ -f $data ]] || "$build_dir/bench/flowarrest_make_dense" -n "$n" --seed 1 -o "$data" >&2

field() { sed -n "s/.* $2=\([^ ]*\).*/\1/p" <<<"$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

fixed=() controlled=()
for ((r = 1; r <= repeats; ++r)); do
  line=$("$build_dir/bench/flowarrest_bench" "$data" --steps "$steps")
  fixed+=("$(field "$line" ns_per_particle_step)")
  line=$("$build_dir/bench/flowarrest_bench" "$data" --steps "$steps" --stress-control)
  controlled+=("$(field "$line" ns_per_particle_step)")
  echo "[overhead] repeat $r: fixed ${fixed[-1]} ns, stress-controlled ${controlled[-1]} ns" >&2
done
f=$(median "${fixed[@]}")
c=$(median "${controlled[@]}")
echo "N=$n steps=$steps repeats=$repeats: fixed cell $f ns, stress-controlled $c ns per particle-step (medians)"
awk -v f="$f" -v c="$c" -v n="$n" 'BEGIN { printf "stress_control_overhead N=%d: %.1f%%\n", n, 100 * (c / f - 1) }'
