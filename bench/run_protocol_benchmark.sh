#!/usr/bin/env bash
# The paper's own workload, side by side with LAMMPS: the stress-controlled cell (fix nph/sphere
# x y z p_a, xy -tau_a, Pdamp 10, drag 0.01 = both of the paper's cell drags 2e-3, nreset 1,
# flip yes) at p_a = 1e-4, tau_a/p_a = 0.351, mu_s = 1, in two phases:
#   dense:  from a packing compacted at p_a (flowarrest run, paper set-up, tau_a = 0, t = 2000)
#   dilute: from the random gas at phi = 0.05 that the protocol starts from
# (the gas after 5 tau0 of the protocol, its first output). Each phase runs S steps in flowarrest_bench (on each thread count asked for) and in LAMMPS
# serial, alternately, R times; the medians of the step loops' times (LAMMPS: "Loop time") are
# compared. Last lines: "speedup_vs_lammps_serial_protocol N=...: Y" (dense phase, one thread)
# and "speedup_vs_lammps_serial_protocol_dilute N=...: Y". See docs/performance.md.
# --cpu C runs the one-thread flowarrest runs and LAMMPS serial on core C (taskset), so that both
# programs are timed on the same core: a virtual machine's cores need not be equally fast
# (bench/thread_costs.cpp measures them). When several threads are timed, the costs of sharing
# work between the cores (flowarrest_thread_costs: the cache line's round trip between them, which
# moves two-thread figures by up to a quarter on a virtual machine, and each core's speed) are
# printed before and after the runs, so that the figures come with the machine they were taken on.
# Usage: bench/run_protocol_benchmark.sh [-n N] [-s STEPS] [-r REPEATS] [-t "1 2"] [--cpu C]
#                                        [--no-build]
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
n=10000 steps=5000 repeats=5 thread_list="1 2" build=1 cpu=
build_dir=${BUILD_DIR:-$repo/build}
data_dir=${DATA_DIR:-$repo/bench/data}
die() { echo "run_protocol_benchmark.sh: error: $*" >&2; exit 1; }
log() { echo "[protocol] $*" >&2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    -n) n=$2; shift 2 ;;
    -s) steps=$2; shift 2 ;;
    -r) repeats=$2; shift 2 ;;
    -t) thread_list=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ $n =~ ^[0-9]+$ && $steps =~ ^[0-9]+$ && $repeats =~ ^[0-9]+$ ]] ||
  die "-n, -s and -r take whole numbers (got '$n', '$steps', '$repeats')"
command -v lmp >/dev/null || die "LAMMPS (lmp, Debian package lammps) not found"
pin=()
if [[ -n $cpu ]]; then
  [[ $cpu =~ ^[0-9]+$ ]] || die "--cpu takes a core number (got '$cpu')"
  taskset -c "$cpu" true 2>/dev/null || die "--cpu $cpu: cannot run on that core (taskset)"
  pin=(taskset -c "$cpu")
fi
if ((build)); then
  cmake --build "$build_dir" -j2 --target flowarrest flowarrest_bench flowarrest_thread_costs \
    >/dev/null
fi
fa="$build_dir/app/flowarrest"
fa_bench="$build_dir/bench/flowarrest_bench"
several=0
for t in $thread_list; do ((t > 1)) && several=1; done
# The machine's costs of sharing work (a line of key=value fields), when threads share a run and
# the machine has two cores.
machine() {
  ((several)) || return 0
  if [[ -x $build_dir/bench/flowarrest_thread_costs ]] && (($(nproc) >= 2)); then
    echo "machine $1: $("$build_dir/bench/flowarrest_thread_costs")"
  fi
}
p_a=1e-4 tau_ratio=0.351
mkdir -p "$data_dir"
logs=$(mktemp -d "$data_dir/protocol.XXXXXX")
trap 'rm -rf "$logs"' EXIT

# The two starting states, made once by flowarrest itself and kept in the data directory.
setup="$repo/examples/paper/paper_setup.toml"
gas="$data_dir/protocol_gas_N${n}_seed1.data"
dense="$data_dir/protocol_compacted_N${n}_seed1.data"
if [[ ! -f $gas ]]; then
  log "N=$n: the random gas at phi = 0.05 -> $gas"
  "$fa" run "$setup" --set system.n="$n" --set run.t_max=5 --out "$logs/gas" -q
  cp "$logs/gas/final.data" "$gas"
fi
if [[ ! -f $dense ]]; then
  log "N=$n: compacting at p_a (tau_a = 0, t = 2000; minutes at N = 1e4) -> $dense"
  "$fa" run "$setup" --set system.n="$n" --set stress.tau_ratio=0 --set run.t_max=2000 \
    --set run.stop_at_arrest=false --out "$logs/dense" -q
  cp "$logs/dense/final.data" "$dense"
fi

cat >"$logs/in.protocol" <<EOF
# Written by bench/run_protocol_benchmark.sh: the paper's stress-controlled cell in LAMMPS.
units           lj
atom_style      sphere
boundary        p p p
comm_modify     vel yes
read_data       \${data}
pair_style      gran/hooke/history 1.0 1.0 0.5 0.25 1.0 1
pair_coeff      * *
neighbor        0.3 bin
neigh_modify    delay 0 every 1 check yes
timestep        0.02
fix             cell all nph/sphere x $p_a $p_a 10 y $p_a $p_a 10 z $p_a $p_a 10 &
                xy \${pxy} \${pxy} 10 xz 0 0 10 yz 0 0 10 ptemp 1.0 drag 0.01 nreset 1 &
                pchain 0 flip yes
thermo_style    custom step pxx pxy lx xy
thermo          \${steps}
run             \${steps}
EOF

field() { sed -n "s/.* $2=\([^ ]*\).*/\1/p" <<<"$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ns() { awk -v s="$1" -v n="$n" -v k="$steps" 'BEGIN { printf "%.2f", 1e9 * s / (n * k) }'; }

declare -A result
machine before
for phase in dense dilute; do
  data=$dense pxy=$(awk -v p="$p_a" -v r="$tau_ratio" 'BEGIN { printf "%.10g", -p * r }')
  [[ $phase == dilute ]] && data=$gas
  declare -A fa_s=()
  lmp_s=() measure_steps=()
  for ((r = 1; r <= repeats; ++r)); do
    for t in $thread_list; do
      on=()
      [[ $t == 1 ]] && on=("${pin[@]}")
      line=$("${on[@]}" "$fa_bench" "$data" --steps "$steps" --stress-control --pressure "$p_a" \
        --tau-ratio "$tau_ratio" --drag 0.01 --threads "$t")
      fa_s[$t]+="$(field "$line" seconds) "
      if [[ $t == "${thread_list%% *}" ]]; then measure_steps+=("$(field "$line" measure_steps)"); fi
    done
    (cd "$logs" && "${pin[@]}" lmp -in in.protocol -var data "$data" -var steps "$steps" -var pxy "$pxy" \
      -log "$logs/lmp.log" -screen none) || die "LAMMPS failed: see $logs/lmp.log"
    loop=$(sed -n 's/^Loop time of \([0-9.eE+-]*\) on .*/\1/p' "$logs/lmp.log" | tail -n 1)
    [[ -n $loop ]] || die "no 'Loop time' in the LAMMPS log"
    lmp_s+=("$loop")
    log "$phase repeat $r: LAMMPS $loop s; flowarrest $(for t in $thread_list; do echo -n "${t}T $(echo "${fa_s[$t]}" | awk '{print $NF}') s "; done)"
  done
  lmp_median=$(median "${lmp_s[@]}")
  echo "N=$n $phase phase, $steps steps, median of $repeats: LAMMPS serial $(ns "$lmp_median") ns per particle-step"
  for t in $thread_list; do
    # shellcheck disable=SC2086
    m=$(median ${fa_s[$t]})
    echo "N=$n $phase phase: flowarrest $t thread(s) $(ns "$m") ns per particle-step," \
      "$(awk -v a="$lmp_median" -v b="$m" 'BEGIN { printf "%.2f", a / b }')x LAMMPS serial"
    result[$phase,$t]=$(awk -v a="$lmp_median" -v b="$m" 'BEGIN { printf "%.2f", a / b }')
  done
  # One output's measurement (contact network, stress, fabric) on the phase's final state, in
  # steps of the run: a run measures once per output interval (250 steps at the paper's).
  echo "N=$n $phase phase: one measurement costs $(median "${measure_steps[@]}") steps" \
    "(flowarrest ${thread_list%% *} thread(s), median of $repeats)"
done
machine after
first=${thread_list%% *}
echo "speedup_vs_lammps_serial_protocol_dilute N=$n: ${result[dilute,$first]}"
echo "speedup_vs_lammps_serial_protocol N=$n: ${result[dense,$first]}"
