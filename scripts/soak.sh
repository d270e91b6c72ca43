#!/usr/bin/env bash
# The soak run of issue 16: `vloc localize` driving a test-world session back and forth
# (--passes) for 10,000 frames or more, its resident memory sampled through the run and the ATE
# of every pass, which must not grow.
#
#   scripts/soak.sh WORLD_DIR MAP OUT_DIR [SESSION] [PASSES]
#
# SESSION defaults to night, PASSES to 9 (the benchmark preset's 1200 frames: 10,792 frames).
# Extra `vloc localize` options: $VLOC_SOAK_ARGS (for example --mode handcrafted with an ORB
# map). Writes OUT_DIR/{traj,groundtruth}.txt, stats.json, log.csv, memory.txt (frames, MiB)
# and prints the memory every 1000 frames and the ATE (no alignment, map frame) of each pass.
# The build is $VLOC_BUILD_DIR (default build/).
set -euo pipefail
if [[ $# -lt 3 || $# -gt 5 ]]; then
  echo "usage: $0 WORLD_DIR MAP OUT_DIR [SESSION] [PASSES]" >&2
  exit 2
fi
repo=$(cd "$(dirname "$0")/.." && pwd)
vloc="${VLOC_BUILD_DIR:-$repo/build}/bin/vloc"
world=$1
map=$2
out=$3
session=${4:-night}
passes=${5:-9}
[[ -x "$vloc" ]] || { echo "$vloc: not built (cmake --build build)" >&2; exit 1; }
[[ -f "$map" ]] || { echo "$map: no such map" >&2; exit 1; }
sequence="$world/$session"
mkdir -p "$out"
info=$("$vloc" dataset info --sequence "$sequence")
duration=$(awk '/^duration:/ {print $2}' <<<"$info")
first_s=$(awk '!/^#/ {print $1; exit}' "$sequence/frames.txt")
start=$SECONDS
# shellcheck disable=SC2086
"$vloc" localize --map "$map" --sequence "$sequence" --passes "$passes" --out "$out/traj.txt" \
  --groundtruth-out "$out/groundtruth.txt" --stats "$out/stats.json" --log "$out/log.csv" \
  ${VLOC_SOAK_ARGS:-} | tee "$out/summary.txt"
echo "soak: $((SECONDS - start)) s"

# The memory samples: "samples": [[frames, MiB], ...] in the stats.
tr -d ' \n' <"$out/stats.json" | grep -o '"samples":\[\[[^]]*\]\(,\[[^]]*\]\)*\]' |
  sed 's/"samples":\[//; s/\]$//; s/\],\[/\n/g; s/[][]//g' | tr ',' ' ' >"$out/memory.txt"
echo "resident memory (frames MiB), every 1000 frames:"
awk '$1 % 1000 == 0 || NR == 1 {printf "  %6d %7.1f\n", $1, $2} {last = $0} END {split(last, v, " ");
  printf "  %6d %7.1f (last)\n", v[1], v[2]}' "$out/memory.txt"
awk -v half="$(awk 'END {print int($1 / 2)}' "$out/memory.txt")" '
  $1 >= half && !seen {seen = 1; f0 = $1; m0 = $2} {f1 = $1; m1 = $2}
  END { if (f1 > f0) printf "growth over the second half: %.2f MiB per 1000 frames\n",
        1000 * (m1 - m0) / (f1 - f0) }' "$out/memory.txt"

# Each pass spans the recording's duration: its frames lie in [first + k D, first + (k+1) D).
echo "ATE per pass (no alignment):"
for ((k = 0; k < passes; k++)); do
  lo=$(awk -v f="$first_s" -v d="$duration" -v k="$k" 'BEGIN {printf "%.6f", f + k * d - 1e-6}')
  hi=$(awk -v f="$first_s" -v d="$duration" -v k="$k" 'BEGIN {printf "%.6f", f + (k + 1) * d - 1e-6}')
  for file in traj groundtruth; do
    awk -v lo="$lo" -v hi="$hi" '/^#/ || ($1 >= lo && $1 < hi)' "$out/$file.txt" >"$out/pass_$file.txt"
  done
  frames=$(grep -vc '^#' "$out/pass_traj.txt" || true)
  ate=$("$vloc" eval ate --gt "$out/pass_groundtruth.txt" --est "$out/pass_traj.txt" --align none \
        2>/dev/null | awk '/ATE translation RMSE/ {print $4}')
  printf '  pass %d (%s): %5d localized frames, ATE %s m\n' "$((k + 1))" \
    "$([[ $((k % 2)) == 0 ]] && echo forward || echo backward)" "$frames" "${ate:-n/a}"
done
rm -f "$out/pass_traj.txt" "$out/pass_groundtruth.txt"
