#!/usr/bin/env bash
# One-image localization on real images (issue 13's real-image table): a map from the first half
# of a recording with reference poses, and the frames of the second half localized in it, as
# recorded and made "night" (darker, noisier, blurred: `vloc dataset convert --degrade night`),
# every STEP-th frame, without a prediction (global localization) and with a perturbed one.
#
#   scripts/localization_split.sh SEQUENCE_DIR OUT_DIR [FEATURES] [MAP_CONFIG]
#
# FEATURES: the map's feature (default xfeat); MAP_CONFIG: a `vloc map build --config` file
# (default none: map build's defaults for the recording's sensor). STEP: $VLOC_SPLIT_STEP
# (default 5). The prediction's error: $VLOC_SPLIT_PERTURB (metres,degrees; default 1,5 as for a
# vehicle, 0.1,5 for RGB-D recordings, which are handheld at room scale). The build is $VLOC_BUILD_DIR (default build/). Writes OUT_DIR/{map_half,
# query_day,query_night}/ (vloc sequences), map.vmap and one JSON per query set and mode, and
# prints each recall table.
set -euo pipefail
if [[ $# -lt 2 || $# -gt 4 ]]; then
  echo "usage: $0 SEQUENCE_DIR OUT_DIR [FEATURES] [MAP_CONFIG]" >&2
  exit 2
fi
repo=$(cd "$(dirname "$0")/.." && pwd)
vloc="${VLOC_BUILD_DIR:-$repo/build}/bin/vloc"
sequence=$1
out=$2
features=${3:-xfeat}
config=${4:-}
step=${VLOC_SPLIT_STEP:-5}
perturb=${VLOC_SPLIT_PERTURB:-}
[[ -x "$vloc" ]] || { echo "$vloc: not built (cmake --build build)" >&2; exit 1; }
mkdir -p "$out"
info=$("$vloc" dataset info --sequence "$sequence")
frames=$(awk '/^frames:/ {print $2}' <<<"$info")
sensor=$(awk '/^sensor:/ {print $2}' <<<"$info")
[[ -n "$frames" && "$frames" -ge 4 ]] || { echo "$sequence: too few frames ($frames)" >&2; exit 1; }
if [[ -z "$perturb" ]]; then
  if [[ "$sensor" == rgbd ]]; then perturb=0.1,5; else perturb=1,5; fi
fi
half=$((frames / 2))
echo "split: $frames frames of $sequence; map from frames 0-$((half - 1)), queries from $half on"
"$vloc" -q dataset convert --sequence "$sequence" --out "$out/map_half" --end-frame "$half"
"$vloc" -q dataset convert --sequence "$sequence" --out "$out/query_day" --first-frame "$half"
"$vloc" -q dataset convert --sequence "$sequence" --out "$out/query_night" --first-frame "$half" \
  --degrade night
build_args=(--sequence "$out/map_half" --features "$features" --out "$out/map.vmap")
if [[ -n "$config" ]]; then build_args+=(--config "$config"); fi
"$vloc" map build "${build_args[@]}"
for query in day night; do
  for mode in global prior; do
    args=(--map "$out/map.vmap" --sequence "$out/query_$query" --step "$step"
          --json "$out/${query}_$mode.json")
    if [[ $mode == prior ]]; then args+=(--perturb-prior "$perturb"); fi
    echo "== queries $query, $mode"
    "$vloc" localize-image "${args[@]}" 2>/dev/null
  done
done
