#!/usr/bin/env bash
# An A/B comparison of two commits' speed that does not hang on where the code lands: on the
# development machine two builds whose hot loops are the same instructions differed by 1-2 ns per
# particle-step, the sign depending on the alignment of functions and loops (docs/performance.md,
# "Cores of unequal speed ..."). Each commit is built several times, with functions and loops
# aligned to each of the given boundaries (-falign-functions=K -falign-loops=K), configured by
# the commit's release preset (CMakePresets.json: its compiler), and every build
# runs flowarrest_bench on the paper's workload (the stress-controlled cell at p_a = 1e-4,
# tau_a/p_a = 0.351, from the compacted packing that bench/run_protocol_benchmark.sh makes),
# builds and commits alternating, R rounds. Printed: each build's median, each commit's median
# over all its runs, and the last line
#   ab_layouts B/A: X
# (the ratio of the medians, B's cost over A's: below 1 when B is faster). `-t T` runs T threads
# (`flowarrest_bench --threads T`; with --cpu C, on the cores C to C + T - 1).
# Usage: bench/ab_layouts.sh [-n N] [-s STEPS] [-r ROUNDS] [-t THREADS] [--aligns "16 32 64"]
#        [--cpu C] A B
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
n=10000 steps=2000 rounds=3 threads=1 aligns="16 32 64" cpu=""
data_dir=${DATA_DIR:-$repo/bench/data}
die() { echo "ab_layouts.sh: error: $*" >&2; exit 1; }
log() { echo "[ab] $*" >&2; }
revs=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -n) n=$2; shift 2 ;;
    -s) steps=$2; shift 2 ;;
    -r) rounds=$2; shift 2 ;;
    -t) threads=$2; shift 2 ;;
    --aligns) aligns=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) revs+=("$1"); shift ;;
  esac
done
((${#revs[@]} == 2)) || die "give two commits, A and B (see --help)"
[[ $n =~ ^[0-9]+$ && $steps =~ ^[0-9]+$ && $rounds =~ ^[0-9]+$ && $threads =~ ^[0-9]+$ ]] &&
  ((rounds > 0 && threads > 0)) ||
  die "-n, -s, -r and -t take whole numbers (got '$n', '$steps', '$rounds', '$threads')"
for k in $aligns; do [[ $k =~ ^[0-9]+$ ]] || die "--aligns: '$k' is not a whole number"; done
pin=()
if [[ -n $cpu ]]; then
  [[ $cpu =~ ^[0-9]+$ ]] || die "--cpu takes a core number (got '$cpu')"
  cores="$cpu-$((cpu + threads - 1))"
  taskset -c "$cores" true 2>/dev/null || die "--cpu $cpu: cannot run on cores $cores (taskset)"
  pin=(taskset -c "$cores")
fi
data="$data_dir/protocol_compacted_N${n}_seed1.data"
[[ -f $data ]] || die "$data is missing: bench/run_protocol_benchmark.sh -n $n makes it"
for rev in "${revs[@]}"; do
  git -C "$repo" rev-parse --verify --quiet "$rev^{commit}" >/dev/null || die "'$rev' is not a commit"
done

work=$(mktemp -d)
cleanup() {
  for side in a b; do
    [[ -d $work/$side ]] && git -C "$repo" worktree remove --force "$work/$side" 2>/dev/null
  done
  git -C "$repo" worktree prune
  rm -rf "$work"
}
trap cleanup EXIT

# The builds: bench programs only, one build directory per commit and alignment.
builds=()
for side in a b; do
  rev=${revs[0]}
  [[ $side == b ]] && rev=${revs[1]}
  git -C "$repo" worktree add --detach -q "$work/$side" "$rev"
  for k in $aligns; do
    log "building $rev (its release preset) with -falign-functions=$k -falign-loops=$k"
    # The commit's release preset, so that each commit is built with the compiler and options
    # that `cmake --preset release` gives it.
    cmake -S "$work/$side" --preset release -B "$work/build-$side-$k" \
      -DCMAKE_CXX_FLAGS="-falign-functions=$k -falign-loops=$k" >/dev/null
    cmake --build "$work/build-$side-$k" -j2 --target flowarrest_bench >/dev/null
    builds+=("$side-$k")
  done
done

field() { sed -n "s/.* $2=\([^ ]*\).*/\1/p" <<<"$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
declare -A runs med
for ((r = 1; r <= rounds; ++r)); do
  for build in "${builds[@]}"; do
    line=$("${pin[@]}" "$work/build-$build/bench/flowarrest_bench" "$data" --steps "$steps" \
      --stress-control --pressure 1e-4 --tau-ratio 0.351 --drag 0.01 --threads "$threads")
    ns=$(field "$line" ns_per_particle_step)
    [[ -n $ns ]] || die "unexpected flowarrest_bench output: $line"
    runs[$build]+="$ns "
    log "round $r, ${build%%-*} (${revs[$([[ ${build%%-*} == a ]] && echo 0 || echo 1)]}) aligned to ${build#*-}: $ns ns"
  done
done
for side in a b; do
  all=()
  for k in $aligns; do
    # shellcheck disable=SC2206
    these=(${runs[$side-$k]})
    all+=("${these[@]}")
    echo "${side^^} aligned to $k: median $(median "${these[@]}") ns per particle-step (${these[*]})"
  done
  med[${side}]=$(median "${all[@]}")
  echo "${side^^} (${revs[$([[ $side == a ]] && echo 0 || echo 1)]}): median over all builds $(median "${all[@]}") ns per particle-step"
done
echo "ab_layouts B/A: $(awk -v a="${med[a]}" -v b="${med[b]}" 'BEGIN { printf "%.3f", b / a }')"
