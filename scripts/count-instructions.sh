#!/usr/bin/env bash
# Counts the CPU instructions one dao-bench frame costs on lavapipe, exactly and repeatably.
#
#   scripts/count-instructions.sh [--bin DIR] [--frames N] [--model FILE] [DAO-BENCH OPTIONS...]
#
# On a shared 2-core VM a frame's time moves by +-50 % from one minute to the next, so an A/B of a
# shader change by timing needs many alternating rounds and still misreads a 10 % step. The
# number of instructions does not move: this runs dao-bench under valgrind's cachegrind (every
# instruction of lavapipe's JIT-compiled shaders counted, threads serialised) twice, with 2 and
# 2 + N frames, and prints the difference over N: the instructions of one frame, with the load,
# the hierarchy build and the shader compilation (the shader cache is off) cancelled out.
# With fine receivers the same settings give the same count to the last digit. With coarse
# receivers (CesiumMan from subdiv 1) the refine list's order comes from atomics, which the threads'
# schedule can change, and the count moves by about +-0.6 % between runs (docs/PERFORMANCE.md,
# session 27): repeat a run to tell changes of 1-2 % apart. Instructions are not time (divisions
# and cache misses cost more than one), so a change that the count favours is still timed before
# it lands (docs/PERFORMANCE.md, session 20).
#
# The frames step through the clip as dao-bench's timed frames do. A whole frame counts: skin,
# refine, disks, refit, occlusion, carry and the shade pass; `--threshold 0.0001 --dark-threshold 0
# --near-field 0` leaves almost nothing to the walk and measures the rest.
#
# --bin DIR: the folder of the dao-bench to run (default build/release/bin); --frames N: frames
# counted (default 4); --model FILE: the model (default CesiumMan from ../shared/models when
# present and no --scene is given, else dao-bench's built-in scene). Everything else goes to
# dao-bench (--subdiv 1 unless given; the script sets --frames and --warmup). Relative paths are
# taken from where it is called. About a minute at CesiumMan subdiv 1. When valgrind is missing
# it runs scripts/install-deps.sh valgrind, which also installs any other missing package.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

fail() { echo "error: $*" >&2; exit 1; }

bin="$root/build/release/bin"
frames=4
model=""
[ -f "$root/../shared/models/CesiumMan/CesiumMan.glb" ] && model="$root/../shared/models/CesiumMan/CesiumMan.glb"
args=()
subdiv=0
while [ $# -gt 0 ]; do
  case "$1" in
    --bin|--frames|--model)
      [ $# -ge 2 ] || fail "$1 needs a value"
      case "$1" in --bin) bin="$2" ;; --frames) frames="$2" ;; --model) model="$2" ;; esac
      shift 2 ;;
    --bin=*) bin="${1#*=}"; shift ;;
    --frames=*) frames="${1#*=}"; shift ;;
    --model=*) model="${1#*=}"; shift ;;
    --warmup|--warmup=*) fail "the script sets dao-bench's --warmup (0) and --frames itself" ;;
    -h|--help) sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *)
      case "$1" in --subdiv|--subdiv=*) subdiv=1 ;; --scene|--scene=*) model="" ;; esac
      args+=("$1"); shift ;;
  esac
done
[ "$subdiv" = 1 ] || args+=(--subdiv 1)
[[ "$frames" =~ ^[1-9][0-9]*$ ]] || fail "--frames must be a positive integer"
[ -x "$bin/dao-bench" ] || fail "no dao-bench in $bin (scripts/build.sh release builds it)"
command -v valgrind >/dev/null || "$root/scripts/install-deps.sh" valgrind || fail "could not install valgrind"

export MESA_SHADER_CACHE_DISABLE=true
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="$work/runtime"
  mkdir -m 700 "$XDG_RUNTIME_DIR"
fi

count() {  # frames -> instructions of the whole run
  local log="$work/run$1.log"
  if ! valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
      "$bin/dao-bench" ${model:+"$model"} "${args[@]}" --frames "$1" --warmup 0 >"$work/out$1.txt" 2>"$log"; then
    grep -m1 "^error:" "$log" >&2 || { echo "error: dao-bench failed under valgrind; its last lines:" >&2; tail -5 "$log" >&2; }
    exit 1
  fi
  sed -n 's/^==[0-9]*== I *refs: *//p' "$log" | tr -d ,
}
base=$(count 2) || exit 1  # (an error inside $(...) ends only the subshell)
more=$(count $((2 + frames))) || exit 1
[ -n "$base" ] && [ -n "$more" ] || fail "valgrind printed no instruction count"
per=$(( (more - base) / frames ))
giga=$(awk -v n="$per" 'BEGIN { printf "%.3f", n / 1e9 }')
echo "instructions per frame: $per ($giga G), frames 3-$((2 + frames)) of dao-bench ${model:-(built-in scene)} ${args[*]}"
