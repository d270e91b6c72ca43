#!/usr/bin/env bash
# The demo: sets up and builds vloc (scripts/setup.sh), then runs its main job on built-in data and
# writes everything a person would look at into out/demo/ (or $VLOC_DEMO_OUT):
#   1. renders the synthetic garage world in day and night conditions, with exact ground truth;
#   2. measures how hard matching across those conditions is for ORB and XFeat (the paper's Fig. 1);
#   3. runs ORB visual odometry on real TUM RGB-D data (when ../shared is there) and evaluates it
#      against the ground truth, with plots;
#   4. builds a prior map of learned features from the day session and reports its size, then
#      localizes night frames in it without any prediction, against an ORB map of the same frames;
#   4c. localizes the whole night drive in the map (vloc localize: ORB tracking every frame,
#      XFeat on a few keyframes, the joint BA), from a cold start, against the handcrafted ORB map,
#      learned features on every frame and bare odometry, scored and drawn over the map;
#   5. matches a real night/morning pair with ORB and with XFeat, drawn side by side.
# Steps whose inputs are absent (the shared data or models) are skipped with a message.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
"$repo/scripts/setup.sh"
build_dir=${VLOC_BUILD_DIR:-$repo/build}
vloc="$build_dir/bin/vloc"
out=${VLOC_DEMO_OUT:-$repo/out/demo}
data=${VLOC_DATA_DIR:-$repo/../shared/data}
models=${VLOC_MODEL_DIR:-$repo/../shared/models}
mkdir -p "$out"
step() { printf '\n== %s\n' "$*"; }

step "1. Rendering the synthetic world (day, night; 60 frames each) into $out/world"
"$vloc" synth --preset small --frames 60 --sessions day,night --out "$out/world"

step "2. How well ORB (and XFeat) match within and across conditions"
if [[ -f "$models/xfeat.onnx" ]]; then
  "$vloc" synth check "$out/world" --model orb,xfeat --model-dir "$models"
else
  "$vloc" synth check "$out/world"
fi

if [[ -d "$data/tum_rgbd_fr1_rpy" ]]; then
  step "3. ORB RGB-D odometry on TUM fr1_rpy (real images, fast rotation), scored against ground truth"
  "$vloc" odometry --sequence "$data/tum_rgbd_fr1_rpy" --out "$out/fr1_rpy_odometry.txt" \
    --stats "$out/fr1_rpy_odometry_stats.json"
  "$vloc" eval ate --gt "$data/tum_rgbd_fr1_rpy/groundtruth.txt" \
    --est "$out/fr1_rpy_odometry.txt" --align se3 --plot "$out/plots/fr1_rpy"
  "$vloc" eval rpe --gt "$data/tum_rgbd_fr1_rpy/groundtruth.txt" \
    --est "$out/fr1_rpy_odometry.txt" --delta 1 --unit frames
else
  echo "skipped: no TUM data in $data (set VLOC_DATA_DIR)"
fi

if [[ -f "$models/xfeat.onnx" ]]; then
  step "4. A prior map of XFeat features from the day session"
  "$vloc" map build --sequence "$out/world/day" --features xfeat --model-dir "$models" \
    --out "$out/day_xfeat.vmap"
  "$vloc" map info "$out/day_xfeat.vmap"
  "$vloc" map export-ply "$out/day_xfeat.vmap" "$out/day_xfeat.ply"
  step "4b. Every 5th night frame localized in the day maps, without a prediction: XFeat, then ORB"
  "$vloc" localize-image --map "$out/day_xfeat.vmap" --model-dir "$models" \
    --sequence "$out/world/night" --step 5 --json "$out/night_in_day_xfeat.json"
  "$vloc" -q map build --sequence "$out/world/day" --features orb --out "$out/day_orb.vmap"
  "$vloc" localize-image --map "$out/day_orb.vmap" --sequence "$out/world/night" --step 5 \
    --json "$out/night_in_day_orb.json"
  step "4c. The night drive localized in the day map: hierarchical (cold start), handcrafted, learned, odometry"
  night="$out/world/night"
  "$vloc" localize --map "$out/day_xfeat.vmap" --model-dir "$models" --sequence "$night" \
    --out "$out/night_hierarchical.txt" --stats "$out/night_hierarchical.json" --log "$out/night_hierarchical.csv"
  "$vloc" -q localize --mode handcrafted --map "$out/day_orb.vmap" --initial-pose first-groundtruth \
    --sequence "$night" --out "$out/night_handcrafted.txt" --stats "$out/night_handcrafted.json"
  "$vloc" -q localize --mode learned --map "$out/day_xfeat.vmap" --model-dir "$models" \
    --sequence "$night" --out "$out/night_learned.txt" --stats "$out/night_learned.json"
  "$vloc" -q localize --mode odometry --initial-pose first-groundtruth --sequence "$night" \
    --out "$out/night_odometry.txt" --stats "$out/night_odometry.json"
  for mode in hierarchical handcrafted learned odometry; do
    printf '%-13s ' "$mode"
    "$vloc" eval ate --gt "$night/groundtruth.txt" --est "$out/night_$mode.txt" --align none | tail -1
  done
  "$vloc" eval plot --map "$out/day_xfeat.vmap" --gt "$night/groundtruth.txt" \
    --est "hierarchical=$out/night_hierarchical.txt" --est "handcrafted=$out/night_handcrafted.txt" \
    --est "learned=$out/night_learned.txt" --est "odometry=$out/night_odometry.txt" \
    --out "$out/night_localized.png" --title "night drive in the day map"
else
  echo "skipped: no xfeat.onnx in $models (set VLOC_MODEL_DIR)"
fi

if [[ -f "$data/day_night_pair/1.jpg" ]]; then
  step "5. Matching a real night/morning pair: ORB against XFeat"
  "$vloc" features match "$data/day_night_pair/1.jpg" "$data/day_night_pair/2.jpg" --model orb \
    --out "$out/day_night_orb.png"
  if [[ -f "$models/xfeat.onnx" ]]; then
    "$vloc" features match "$data/day_night_pair/1.jpg" "$data/day_night_pair/2.jpg" \
      --model xfeat --model-dir "$models" --out "$out/day_night_xfeat.png"
  fi
else
  echo "skipped: no day/night pair in $data (set VLOC_DATA_DIR)"
fi

step "Done: results in $out"
ls "$out"
