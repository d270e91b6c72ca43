#!/usr/bin/env bash
# The ATE of `vloc odometry` on one sequence over six deterministic runs: the mapper inline, its
# result handed to tracking 0, 2, 3, 4, 5 and 6 frames late (`handoff_frames`), as a busy mapper
# thread would. On TUM fr1_rpy one run's ATE moves by up to +-0.001 m with any small change to the
# code or the options (+-0.003 m before the rolling-shutter model; the six runs themselves spread
# 0.0074-0.0083 m); the median of the six is the steadier figure to compare two versions by.
#
#   scripts/odometry_sweep.sh SEQUENCE_DIR [CONFIG.yaml]
#
# The ground truth is SEQUENCE_DIR/groundtruth.txt (TUM and vloc sequences), or $VLOC_SWEEP_GT.
# CONFIG must not set handoff_frames. Runs go two at a time ($VLOC_SWEEP_JOBS); the build is
# $VLOC_BUILD_DIR (default build/).
set -euo pipefail
if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: $0 SEQUENCE_DIR [CONFIG.yaml]" >&2
  exit 2
fi
repo=$(cd "$(dirname "$0")/.." && pwd)
vloc="${VLOC_BUILD_DIR:-$repo/build}/bin/vloc"
sequence=$1
config=${2:-}
gt=${VLOC_SWEEP_GT:-$sequence/groundtruth.txt}
[[ -x "$vloc" ]] || { echo "$vloc: not built (cmake --build build)" >&2; exit 1; }
[[ -f "$gt" ]] || { echo "$gt: no ground truth (set VLOC_SWEEP_GT)" >&2; exit 1; }
[[ -z "$config" || -f "$config" ]] || { echo "$config: no such config file" >&2; exit 1; }
if [[ -n "$config" ]] && grep -q '^handoff_frames:' "$config"; then
  echo "$config: sets handoff_frames, which the sweep varies" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # handoff -> "handoff ate keyframes"
  local n=$1
  { echo "handoff_frames: $n"; [[ -n "$config" ]] && cat "$config"; } > "$work/config_$n.yaml"
  if ! "$vloc" -q odometry --sequence "$sequence" --single-thread --config "$work/config_$n.yaml" \
      --out "$work/trajectory_$n.txt" --stats "$work/stats_$n.json" > "$work/log_$n.txt" 2>&1; then
    echo "handoff $n: vloc odometry failed (its config is 'handoff_frames: $n' then ${config:-nothing}):" >&2
    tail -n 3 "$work/log_$n.txt" >&2
    return 1
  fi
  local ate keyframes
  ate=$("$vloc" eval ate --gt "$gt" --est "$work/trajectory_$n.txt" | awk '/ATE translation RMSE/ {print $4}')
  keyframes=$(grep -o '"keyframes": *[0-9]*' "$work/stats_$n.json" | grep -o '[0-9]*$')
  echo "$n $ate $keyframes"
}
export -f run
export vloc sequence config gt work

printf '0\n2\n3\n4\n5\n6\n' | xargs -P "${VLOC_SWEEP_JOBS:-2}" -I{} bash -c 'run {}' | sort -n > "$work/results"
[[ $(wc -l < "$work/results") -eq 6 ]] || { echo "some runs failed" >&2; exit 1; }
printf 'handoff  ATE (m)   keyframes\n'
awk '{printf "%7d  %.4f  %9d\n", $1, $2, $3}' "$work/results"
sort -g -k2,2 "$work/results" | awk '{a[NR] = $2; s += $2}
  END {printf "median %.4f m, mean %.4f m over %d runs\n", (a[3] + a[4]) / 2, s / NR, NR}'
