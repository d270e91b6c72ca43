#!/usr/bin/env bash
# Sets up vloc on Debian 12 and builds it (Release): installs the Debian packages it needs, puts ONNX
# Runtime into third_party/onnxruntime, configures with CMake and builds into build/ (or $VLOC_BUILD_DIR).
# Non-interactive and idempotent: a second run only checks and rebuilds what changed.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${VLOC_BUILD_DIR:-$repo/build}

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libopencv-dev zlib1g-dev libeigen3-dev libceres-dev libyaml-cpp-dev libcli11-dev libspdlog-dev
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev libnanoflann-dev
  libegl-dev libopengl-dev libgl1-mesa-dri libegl-mesa0
  colmap libsqlite3-dev  # map build --triangulator colmap: the COLMAP program and its database
  clang libclang-rt-14-dev  # libFuzzer for scripts/fuzz_map.sh
)

missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$package")
done
# npm fetches ONNX Runtime; a Node.js installed outside Debian brings its own npm, and Debian's
# npm package would conflict with it.
command -v npm >/dev/null || missing+=(npm)
if ((${#missing[@]} > 0)); then
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo=sudo; fi
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: Debian packages present"
fi

with_ort=ON
if ! "$repo/scripts/get_onnxruntime.sh" "$repo/third_party/onnxruntime"; then
  echo "setup: warning: ONNX Runtime unavailable; building with the OpenCV DNN backend only" >&2
  with_ort=OFF
fi

generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S "$repo" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DVLOC_WITH_ONNXRUNTIME=$with_ort
fi
cmake --build "$build_dir" -j "$(nproc)"
echo "setup: built $build_dir/bin/vloc"
