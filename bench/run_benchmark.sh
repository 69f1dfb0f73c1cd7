#!/usr/bin/env bash
# Benchmark: the same dense frictional packing (phi ~ 0.6, mu_s = 1, made once by compaction and
# stored as a LAMMPS data file) run for the same number of steps in flowarrest, in LAMMPS serial
# and in LAMMPS on several MPI ranks. Prints nanoseconds per particle-step (median of the repeats)
# and the ratios; the last line of stdout is "speedup_vs_lammps_serial N=10000: X".
# Progress goes to stderr. See docs/performance.md.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

sizes="1000 10000 100000"
steps=""               # empty: max(min_steps, particle_steps / N) for each N
particle_steps=20000000
min_steps=200
repeats=3
data_dir="$repo/bench/data"
output=""
seed=1
build_dir="$repo/build"
build=1
lmp_cmd="lmp"
mpirun_cmd="mpirun --allow-run-as-root"
ranks=2
cpu=""

usage() {
  cat <<EOF
Usage: bench/run_benchmark.sh [options]

  -n, --sizes LIST          particle numbers, comma or space separated (default: "$sizes")
  -s, --steps S             run every N for S steps (default: max(MIN, BUDGET / N))
      --particle-steps B    BUDGET of particle-steps per run when --steps is not given
                            (default: $particle_steps)
      --min-steps MIN       least steps per run when --steps is not given (default: $min_steps)
  -r, --repeats R           runs of each program and N; the median is reported (default: $repeats)
  -d, --data-dir DIR        where the dense data files are kept and reused, and the run logs
                            written (default: bench/data, git-ignored)
  -o, --output FILE         also write the table to FILE: CSV if FILE ends in .csv, otherwise
                            markdown (with a description of the machine)
      --seed SEED           seed of the initial gas of the dense packings (default: $seed)
  -b, --build-dir DIR       CMake build directory of flowarrest (default: build)
      --no-build            use the programs already built in the build directory
      --lmp CMD             LAMMPS executable (default: $lmp_cmd)
      --mpirun CMD          MPI launcher (default: "$mpirun_cmd")
      --ranks P             MPI ranks of the parallel LAMMPS run (default: $ranks)
      --cpu C               run flowarrest and LAMMPS serial on core C (taskset), so that both
                            are timed on the same core (a virtual machine's cores need not be
                            equally fast: bench/thread_costs.cpp); default: wherever the system
                            puts them
  -h, --help                this help
EOF
}

die() { echo "run_benchmark.sh: error: $*" >&2; exit 1; }
log() { echo "[bench] $*" >&2; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    -n|--sizes) sizes=${2//,/ }; shift 2 ;;
    -s|--steps) steps=$2; shift 2 ;;
    --particle-steps) particle_steps=$2; shift 2 ;;
    --min-steps) min_steps=$2; shift 2 ;;
    -r|--repeats) repeats=$2; shift 2 ;;
    -d|--data-dir) data_dir=$2; shift 2 ;;
    -o|--output) output=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    -b|--build-dir) build_dir=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --lmp) lmp_cmd=$2; shift 2 ;;
    --mpirun) mpirun_cmd=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done

is_uint() { [[ $1 =~ ^[0-9]+$ ]]; }
# Accepts plain integers and forms like 2e7.
to_uint() { awk -v x="$1" 'BEGIN { if (x !~ /^[0-9]+([.][0-9]+)?([eE][0-9]+)?$/) exit 1; printf "%d\n", x + 0 }'; }
[[ -n $sizes ]] || die "--sizes is empty"
size_list=()
for n in $sizes; do
  v=$(to_uint "$n") || die "--sizes: '$n' is not a whole number"
  (( v >= 2 )) || die "--sizes: N = $v is too small"
  size_list+=("$v")
done
if [[ -n $steps ]]; then
  steps=$(to_uint "$steps") || die "--steps: '$steps' is not a whole number"
  (( steps > 0 )) || die "--steps must be positive"
fi
particle_steps=$(to_uint "$particle_steps") || die "--particle-steps: not a whole number"
if ! is_uint "$min_steps" || (( min_steps == 0 )); then die "--min-steps must be a positive integer"; fi
if ! is_uint "$repeats" || (( repeats == 0 )); then die "--repeats must be a positive integer"; fi
if ! is_uint "$ranks" || (( ranks == 0 )); then die "--ranks must be a positive integer"; fi
[[ $data_dir != *[[:space:]]* ]] || die "--data-dir must not contain spaces (LAMMPS reads the path)"
pin=()
if [[ -n $cpu ]]; then
  is_uint "$cpu" || die "--cpu takes a core number (got '$cpu')"
  taskset -c "$cpu" true 2>/dev/null || die "--cpu $cpu: cannot run on that core (taskset)"
  pin=(taskset -c "$cpu")
fi

read -r -a lmp_argv <<<"$lmp_cmd"
read -r -a mpirun_argv <<<"$mpirun_cmd"
command -v "${lmp_argv[0]}" >/dev/null || die "LAMMPS executable '${lmp_argv[0]}' not found"
(( ranks == 1 )) || command -v "${mpirun_argv[0]}" >/dev/null || die "'${mpirun_argv[0]}' not found"

cores=$(getconf _NPROCESSORS_ONLN 2>/dev/null || nproc --all)
# Every program runs single-threaded; the parallel LAMMPS run gets its cores from MPI ranks.
export OMP_NUM_THREADS=1

# --- flowarrest programs ------------------------------------------------------------------------
if (( build )); then
  log "building flowarrest_make_dense and flowarrest_bench (Release) in $build_dir"
  # The release preset's compiler and options, in whichever directory was asked for.
  cmake -S "$repo" --preset release -B "$build_dir" -DFLOWARREST_BENCH=ON >/dev/null
  cmake --build "$build_dir" -j"$cores" --target flowarrest_make_dense flowarrest_bench >/dev/null
fi
make_dense="$build_dir/bench/flowarrest_make_dense"
fa_bench="$build_dir/bench/flowarrest_bench"
[[ -x $make_dense && -x $fa_bench ]] || die "$make_dense or $fa_bench missing (build them or drop --no-build)"

mkdir -p "$data_dir"
data_dir=$(cd "$data_dir" && pwd)
logs="$data_dir/logs"
mkdir -p "$logs"

# --- LAMMPS input: the same contact model, integrator, skin and rebuild rule ---------------------
lmp_input="$logs/in.bench"
cat >"$lmp_input" <<'EOF'
# Written by bench/run_benchmark.sh: the flowarrest benchmark in LAMMPS.
# Variables: data (data file), steps.
units           lj
atom_style      sphere
boundary        p p p
comm_modify     vel yes
read_data       ${data}
# kn kt gamma_n gamma_t mu_s dampflag: kn = kt = 1, gamma_n = 0.5, gamma_t = 0.25, mu_s = 1
pair_style      gran/hooke/history 1.0 1.0 0.5 0.25 1.0 1
pair_coeff      * *
neighbor        0.3 bin
neigh_modify    delay 0 every 1 check yes
timestep        0.02
fix             integrate all nve/sphere
# Thermo output only at the first and last step: its cost is nothing, and the final kinetic
# energy per atom checks the run against flowarrest's.
thermo_style    custom step ke
thermo          0
run             ${steps}
EOF

# --- helpers ------------------------------------------------------------------------------------
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
# key=value field of a flowarrest_bench line
field() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1 == k { print $2; found = 1 } END { exit !found }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }

# Runs LAMMPS on one data file; prints "ns_per_particle_step neighbor_builds ke_per_atom".
run_lammps() {
  local procs=$1 data=$2 n=$3 s=$4 logfile=$5
  local -a cmd=("${pin[@]}" "${lmp_argv[@]}")
  if (( procs > 1 )); then cmd=("${mpirun_argv[@]}" -np "$procs" "${lmp_argv[@]}"); fi
  rm -f "$logfile"
  if ! "${cmd[@]}" -in "$lmp_input" -var data "$data" -var steps "$s" -log "$logfile" \
      -screen none -nocite </dev/null; then
    [[ ! -f $logfile ]] || tail -n 20 "$logfile" >&2
    die "LAMMPS failed (${cmd[*]}), log: $logfile"
  fi
  # Loop time of T on P procs for S steps with N atoms
  awk -v p="$procs" -v s="$s" -v n="$n" -v f="$logfile" '
    /^Loop time of / { t = $4; lp = $6; ls = $9; ln = $12; prev_thermo = last }
    /^Neighbor list builds = / { builds = $5 }
    /^ *[0-9]+ +[-+0-9.eE]+ *$/ { last = $2 }
    END {
      if (t == "") { print "no Loop time line in " f > "/dev/stderr"; exit 1 }
      if (lp != p || ls != s || ln != n) {
        printf "%s: ran on %s procs, %s steps, %s atoms; expected %s, %s, %s\n", f, lp, ls, ln, p, s, n > "/dev/stderr"
        exit 1
      }
      printf "%.6f %s %s\n", t / (s * n) * 1e9, builds, prev_thermo
    }' "$logfile" || die "could not read the timing of $logfile"
}

# --- machine ------------------------------------------------------------------------------------
cpu_model=$( (lscpu 2>/dev/null || true) | awk -F: '/^Model name/ { sub(/^ +/, "", $2); print $2; exit }')
compiler=$(awk -F= '/^CMAKE_CXX_COMPILER:/ { print $2 }' "$build_dir/CMakeCache.txt" 2>/dev/null || true)
compiler_version=$( ("${compiler:-c++}" --version 2>/dev/null || true) | head -n 1)
commit=$(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ $commit != unknown ]] && [[ -n $(git -C "$repo" status --porcelain --untracked-files=no 2>/dev/null) ]]; then
  commit="$commit (with uncommitted changes)"
fi
lmp_version=$( ("${lmp_argv[@]}" -h 2>/dev/null || true) | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -n 1)
mpi_version=$( ("${mpirun_argv[0]}" --version 2>/dev/null || true) | head -n 1)
machine=(
  "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  "host: $(uname -srm), ${cpu_model:-unknown CPU}, $cores cores"
  "load average at start: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)"
  "flowarrest: commit $commit, ${compiler_version:-unknown compiler}, Release"
  "LAMMPS: ${lmp_version:-unknown version} ($lmp_cmd); MPI: ${mpi_version:-unknown} ($ranks ranks)"
  "serial runs on: $([[ -n $cpu ]] && echo "core $cpu" || echo "any core")"
)
for line in "${machine[@]}"; do echo "# $line"; done
load=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo 0)
if awk -v l="$load" 'BEGIN { exit !(l > 0.5) }'; then
  log "warning: load average $load at start: the machine is not idle, timings will be noisy"
fi

# --- runs ---------------------------------------------------------------------------------------
declare -A fa_ns lmp1_ns lmpp_ns fa_builds lmp_builds steps_of fa_ke lmp_ke
for n in "${size_list[@]}"; do
  data="$data_dir/dense_N${n}_seed${seed}_phi0.6_mu1.data"
  if [[ -f $data ]]; then
    log "N=$n: reusing $data"
  else
    log "N=$n: compacting a random gas to phi = 0.6 (mu_s = 1) -> $data"
    "$make_dense" -n "$n" --seed "$seed" --gas-phi 0.3 --phi 0.6 --mu-s 1 -o "$data" >&2
  fi
  if [[ -n $steps ]]; then s=$steps; else
    s=$(( particle_steps / n )); (( s >= min_steps )) || s=$min_steps
  fi
  steps_of[$n]=$s

  fa=(); l1=(); lp=()
  for (( r = 1; r <= repeats; r++ )); do
    log "N=$n steps=$s repeat $r/$repeats: flowarrest"
    line=$("${pin[@]}" "$fa_bench" "$data" --steps "$s" --mu-s 1 --dt 0.02 --skin 0.3)
    echo "$line" >"$logs/flowarrest_N${n}_r${r}.txt"
    [[ $(field "$line" n) == "$n" && $(field "$line" steps) == "$s" ]] || die "unexpected flowarrest_bench output: $line"
    fa+=("$(field "$line" ns_per_particle_step)")
    fa_builds[$n]=$(field "$line" neighbor_builds)
    fa_ke[$n]=$(field "$line" ke_per_particle)

    log "N=$n steps=$s repeat $r/$repeats: LAMMPS serial"
    out=$(run_lammps 1 "$data" "$n" "$s" "$logs/lammps_N${n}_np1_r${r}.log")
    read -r ns builds ke <<<"$out"
    l1+=("$ns"); lmp_builds[$n]=$builds; lmp_ke[$n]=$ke

    if (( ranks > 1 )); then
      log "N=$n steps=$s repeat $r/$repeats: LAMMPS $ranks ranks"
      out=$(run_lammps "$ranks" "$data" "$n" "$s" "$logs/lammps_N${n}_np${ranks}_r${r}.log")
      read -r ns builds ke <<<"$out"
    fi
    lp+=("$ns")
  done
  fa_ns[$n]=$(median "${fa[@]}")
  lmp1_ns[$n]=$(median "${l1[@]}")
  lmpp_ns[$n]=$(median "${lp[@]}")
  log "N=$n: flowarrest ${fa_ns[$n]} ns, LAMMPS serial ${lmp1_ns[$n]} ns, $ranks ranks ${lmpp_ns[$n]} ns per particle-step"
done

# --- table --------------------------------------------------------------------------------------
header=(N steps "flowarrest ns" "lmp serial ns" "lmp ${ranks} ranks ns" "speedup vs serial"
        "speedup vs ${ranks} ranks" "builds flowarrest/lmp" "ke/N flowarrest" "ke/N lmp")
rows=()
for n in "${size_list[@]}"; do
  rows+=("$n|${steps_of[$n]}|$(printf '%.1f' "${fa_ns[$n]}")|$(printf '%.1f' "${lmp1_ns[$n]}")|$(printf '%.1f' "${lmpp_ns[$n]}")|$(ratio "${lmp1_ns[$n]}" "${fa_ns[$n]}")|$(ratio "${lmpp_ns[$n]}" "${fa_ns[$n]}")|${fa_builds[$n]}/${lmp_builds[$n]}|${fa_ke[$n]}|${lmp_ke[$n]}")
done

echo
echo "ns per particle-step, median of $repeats runs (steps: max($min_steps, $particle_steps/N) unless --steps)"
printf '%8s %7s %14s %14s %14s %18s %18s %22s %14s %14s\n' "${header[@]}"
for row in "${rows[@]}"; do
  IFS='|' read -r -a c <<<"$row"
  printf '%8s %7s %14s %14s %14s %18s %18s %22s %14s %14s\n' "${c[@]}"
done

if [[ -n $output ]]; then
  mkdir -p "$(dirname "$output")"
  if [[ $output == *.csv ]]; then
    { (IFS=,; echo "${header[*]}")
      for row in "${rows[@]}"; do echo "${row//|/,}"; done
    } >"$output"
  else
    { echo "Benchmark of $(date -u '+%Y-%m-%d'): ns per particle-step, median of $repeats runs."
      echo
      for line in "${machine[@]}"; do echo "- $line"; done
      echo
      printf '| %s ' "${header[@]}"; echo '|'
      printf '|---%.0s' "${header[@]}"; echo '|'
      for row in "${rows[@]}"; do echo "| ${row//|/ | } |"; done
    } >"$output"
  fi
  log "table written to $output"
fi

# The headline number: N = 10000 when it was run, otherwise the last N of the list.
key=10000
[[ -n ${fa_ns[$key]:-} ]] || key=${size_list[-1]}
echo
echo "speedup_vs_lammps_serial N=${key}: $(ratio "${lmp1_ns[$key]}" "${fa_ns[$key]}")"
