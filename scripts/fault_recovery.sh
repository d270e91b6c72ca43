#!/usr/bin/env bash
# The fault suite's recovery rate and time (issue 16): `vloc localize` (hierarchical) on query
# sessions of a test world with many injected losses, and how often and how fast it is right
# again after each (within 0.5 m and 5 degrees of the ground truth: the stats' "fault_recovery").
#
#   scripts/fault_recovery.sh WORLD_DIR MAP OUT_DIR [SESSIONS]
#
# WORLD_DIR: a `vloc synth` world; MAP: a map of its day session (`vloc map build`); SESSIONS:
# comma-separated (default night,dusk,season,fog). Each session runs $VLOC_FAULT_RUNS times
# (default 2), the losses shifted by a part of their spacing each time: runs of
# $VLOC_FAULT_LENGTH frames (default 5) of black, frozen, drop, unreadable, missing-right,
# overexposed and missing images and a 2 s time jump, one every $VLOC_FAULT_SPACING frames
# (default 25) from frame 20. Every loss has the frames up to the next one (or as many before
# the end) to recover in: a loss closer to the end is not planned. Then two runs that are not
# losses: the aligner slowed tenfold (slow-aligner) and a hole in the map (map-hole: a fifth of
# the map's keyframes from the middle), reported with their localized frames and ATE.
# The runs play the frames at their timestamps (--realtime), as a camera delivers them, so that
# the aligner keeps the rate it would have on a robot (played as fast as the tracker goes, a
# 10 Hz recording runs about four times faster, and the aligner drops most keyframes after a
# slow global localization); VLOC_FAULT_REALTIME=0 plays them as fast as possible.
# Writes OUT_DIR/<session>_<run>.{txt,json,csv} and prints a line per run and the totals.
# The build is $VLOC_BUILD_DIR (default build/).
set -euo pipefail
if [[ $# -lt 3 || $# -gt 4 ]]; then
  echo "usage: $0 WORLD_DIR MAP OUT_DIR [SESSIONS]" >&2
  exit 2
fi
repo=$(cd "$(dirname "$0")/.." && pwd)
vloc="${VLOC_BUILD_DIR:-$repo/build}/bin/vloc"
world=$1
map=$2
out=$3
sessions=${4:-night,dusk,season,fog}
length=${VLOC_FAULT_LENGTH:-5}
spacing=${VLOC_FAULT_SPACING:-25}
runs=${VLOC_FAULT_RUNS:-2}
[[ -x "$vloc" ]] || { echo "$vloc: not built (cmake --build build)" >&2; exit 1; }
[[ -f "$map" ]] || { echo "$map: no such map" >&2; exit 1; }
mkdir -p "$out"
pace=(--realtime)
[[ ${VLOC_FAULT_REALTIME:-1} == 0 ]] && pace=()
kinds=(black frozen drop unreadable missing-right overexposed missing time-jump)

# The plan of losses for a session of FRAMES frames, starting at frame FIRST.
plan_for() {
  local frames=$1 first=$2 plan="" k=0 at
  for ((at = first; at + spacing <= frames; at += spacing)); do
    local kind=${kinds[$((k % ${#kinds[@]}))]}
    if [[ $kind == time-jump ]]; then
      plan+="${plan:+,}time-jump:$at=2"
    else
      plan+="${plan:+,}$kind:$at-$((at + length - 1))"
    fi
    k=$((k + 1))
  done
  echo "$plan"
}

# The number after "KEY": in a stats file's fault_recovery object (first occurrence).
json_number() { grep -o "\"$2\": [0-9][0-9.eE+-]*" "$1" | head -1 | awk '{print $2}'; }

total_losses=0
total_recovered=0
: >"$out/recovery_s.txt"
IFS=, read -ra session_list <<<"$sessions"
for session in "${session_list[@]}"; do
  sequence="$world/$session"
  frames=$("$vloc" dataset info --sequence "$sequence" | awk '/^frames:/ {print $2}')
  for ((run = 0; run < runs; ++run)); do
    plan=$(plan_for "$frames" $((20 + run * spacing / runs)))
    name="$out/${session}_$run"
    "$vloc" -q localize --map "$map" --sequence "$sequence" --out "$name.txt" --stats "$name.json" \
      --log "$name.csv" --inject "$plan" "${pace[@]}" >"$name.out" 2>"$name.err"
    losses=$(json_number "$name.json" losses)
    recovered=$(json_number "$name.json" recovered)
    total_losses=$((total_losses + losses))
    total_recovered=$((total_recovered + recovered))
    grep -o '"recovery_s": [0-9][0-9.eE+-]*' "$name.json" | awk '{print $2}' >>"$out/recovery_s.txt"
    failed=$(grep -B1 '"recovered": false' "$name.json" | grep -o '"fault": "[^"]*"' |
             sed 's/"fault": //; s/"//g' | paste -sd' ' - || true)
    printf '%-8s run %d: %2d of %2d losses recovered%s\n' "$session" "$run" "$recovered" "$losses" \
      "${failed:+ (not: $failed)}"
  done
done
recovery=$(sort -g "$out/recovery_s.txt" | awk '{v[NR] = $1} END {
  if (NR == 0) { print "none"; exit }
  m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
  p90 = v[int(0.9 * NR + 0.999)]
  printf "median %.2f s, p90 %.2f s, max %.2f s", m, p90, v[NR] }')
awk -v r="$total_recovered" -v n="$total_losses" -v t="$recovery" 'BEGIN {
  printf "recovered %d of %d injected losses (%.1f %%); time to be right again after the loss: %s\n",
         r, n, n ? 100 * r / n : 0, t }'

# The faults that take no frames away: the run must still complete and stay localized.
keyframes=$("$vloc" map info --json "$map" | grep -o '"keyframes": [0-9]*' | awk '{print $2}')
hole_first=$((keyframes * 2 / 5))
hole_last=$((keyframes * 3 / 5 - 1))
session=${session_list[0]}
for fault in slow-aligner "map-hole:$hole_first-$hole_last"; do
  name="$out/${session}_${fault%%:*}"
  "$vloc" -q localize --map "$map" --sequence "$world/$session" --out "$name.txt" \
    --stats "$name.json" --inject "$fault" "${pace[@]}" >"$name.out" 2>"$name.err"
  ate=$("$vloc" eval ate --gt "$world/$session/groundtruth.txt" --est "$name.txt" --align none |
        awk '/ATE translation RMSE/ {print $4}')
  printf '%-8s %-22s localized %s of %s frames, ATE %s m (no alignment)\n' "$session" "$fault" \
    "$(json_number "$name.json" localized_frames)" "$(json_number "$name.json" frames)" "$ate"
done
