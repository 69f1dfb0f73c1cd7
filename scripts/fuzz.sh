#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer for a bounded time (docs/fuzzing.md).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     (default: 60 s for each of the six targets)
#
# Configures and builds build-fuzz (Clang 16, -fsanitize=fuzzer,address,undefined), replays the inputs
# of past findings (fuzz/findings/<target>/: each must pass), then runs each target for SECONDS
# on a copy of its seed corpus in fuzz/corpus/<target>/ (the committed corpus is never changed),
# with -rss_limit_mb=2048 and -timeout=10, and prints per target the
# executions from libFuzzer's final stats and whether it found anything. A finding leaves the
# input that shows it (crash-*, timeout-*, oom-*, leak-*) and the log in
# build-fuzz/fuzz-runs/<target>/; the exit status is 1 if any target found something (or a past
# finding is back), 2 on a usage or build error.
#
# TARGET is a name without its fuzz_ prefix: config lammps_data dump checkpoint
# checkpoint_payload sweep. Environment: FLOWARREST_FUZZ_BUILD (build directory, default
# build-fuzz), FLOWARREST_FUZZ_JOBS (build jobs, default 1), FLOWARREST_FUZZ_ARGS (extra libFuzzer
# flags, e.g. "-seed=1" to repeat a run).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: scripts/fuzz.sh [SECONDS] [TARGET...]" >&2
  exit 2
fi
shift || true
all_targets=(config lammps_data dump checkpoint checkpoint_payload sweep)
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  if [[ ! " ${all_targets[*]} " == *" $t "* ]]; then
    echo "scripts/fuzz.sh: unknown target '$t' (targets: ${all_targets[*]})" >&2
    exit 2
  fi
done

build="${FLOWARREST_FUZZ_BUILD:-$root/build-fuzz}"
jobs="${FLOWARREST_FUZZ_JOBS:-1}"
started=$SECONDS

echo "== configure and build $build"
mkdir -p "$build"
if ! CC=clang-16 CXX=clang++-16 nice cmake -S "$root" -B "$build" -DFLOWARREST_FUZZ=ON \
    -DFLOWARREST_TESTS=OFF -DFLOWARREST_BENCH=OFF -DFLOWARREST_NATIVE=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$build/configure.log" 2>&1; then
  cat "$build/configure.log" >&2
  echo "scripts/fuzz.sh: configure failed" >&2
  exit 2
fi
rm -f "$build/configure.log"
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
if ! nice cmake --build "$build" "${build_targets[@]}" -j "$jobs"; then
  echo "scripts/fuzz.sh: build failed" >&2
  exit 2
fi
built=$SECONDS

# The value of one of libFuzzer's final stats (-print_final_stats=1) in a log, or "?".
final_stat() { sed -n "s/^stat::$1: *\([0-9]*\).*/\1/p" "$2" | tail -n 1 | grep . || echo "?"; }

found_any=0
results=()
row() { printf '%-24s %11s %7s %6s  %s' "$@"; }

# The inputs of past findings (fuzz/findings/<target>/, all fixed) first: each must pass, so a
# reader that breaks again fails here whatever the random search finds.
for t in "${targets[@]}"; do
  inputs=()
  if [[ -d "$root/fuzz/findings/$t" ]]; then
    mapfile -t inputs < <(find "$root/fuzz/findings/$t" -maxdepth 1 -type f | sort)
  fi
  [[ ${#inputs[@]} -gt 0 ]] || continue
  replay="$build/fuzz-runs/replay_$t"
  rm -rf "$replay"
  mkdir -p "$replay"
  log="$replay/replay.log"
  if (cd "$replay" && "$build/fuzz/fuzz_$t" -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="$replay/" "${inputs[@]}" </dev/null >"$log" 2>&1); then
    echo "== fuzz_$t: the ${#inputs[@]} inputs of past findings pass"
  else
    found_any=1
    echo "== fuzz_$t: an input of a past finding FAILS again (log: $log)"
    results+=("$(row "fuzz_$t" - - - "FOUND: a past finding is back, see $log")")
  fi
done

for t in "${targets[@]}"; do
  work="$build/fuzz-runs/$t"
  rm -rf "$work"
  mkdir -p "$work/tmp"
  cp -r "$root/fuzz/corpus/$t" "$work/corpus"
  args=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
        -artifact_prefix="$work/")
  case "$t" in
    config | sweep | lammps_data | dump) args+=(-dict="$root/fuzz/dict/$t.dict") ;;
  esac
  # shellcheck disable=SC2206 # FLOWARREST_FUZZ_ARGS is a list of flags
  args+=(${FLOWARREST_FUZZ_ARGS:-})
  echo "== fuzz_$t for $seconds s (log: $work/fuzz.log)"
  rc=0
  (cd "$work" && TMPDIR="$work/tmp" nice "$build/fuzz/fuzz_$t" "${args[@]}" corpus \
     </dev/null >fuzz.log 2>&1) || rc=$?
  executions=$(final_stat number_of_executed_units "$work/fuzz.log")
  speed=$(final_stat average_exec_per_sec "$work/fuzz.log")
  new_units=$(final_stat new_units_added "$work/fuzz.log")
  artifacts=$(find "$work" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'timeout-*' \
                -o -name 'oom-*' -o -name 'leak-*' \) -printf '%f ')
  artifacts="${artifacts% }"
  if [[ $rc -eq 0 && -z "$artifacts" ]]; then
    result="nothing found"
  else
    found_any=1
    what=$(grep -m 1 -E '==flowarrest-fuzz== FINDING|^SUMMARY:|ERROR: libFuzzer|==ERROR:' \
           "$work/fuzz.log" || echo "exit status $rc")
    result="FOUND: ${what} -> ${artifacts:-no input saved} (exit $rc)"
  fi
  results+=("$(row "fuzz_$t" "$executions" "$speed" "$new_units" "$result")")
done

echo
echo "== libFuzzer, $seconds s per target" \
  "(build $((built - started)) s, total $((SECONDS - started)) s)"
row target executions exec/s new result
echo
printf '%s\n' "${results[@]}"
exit $found_any
