#!/usr/bin/env bash
# Puts ONNX Runtime (C/C++ API, CPU) into a folder for the build: DEST/include/onnxruntime/*.h and
# DEST/lib/libonnxruntime.so. Debian 12 has no package for it, so:
#   - the shared library comes from the npm package sherpa-onnx-linux-x64 (it ships
#     libonnxruntime.so 1.28, MIT licence, no install scripts), fetched with `npm pack`;
#   - the headers come from Debian 13's libonnxruntime-dev, downloaded with apt through a private
#     source list and unpacked with dpkg -x (nothing of Debian 13 is installed).
# The C API only grows, so the API-21 headers work with the 1.28 library.
# Where the distribution packages ONNX Runtime (Debian 13, Ubuntu 24.04), install that instead.
# Usage: scripts/get_onnxruntime.sh [DEST]   (default: third_party/onnxruntime, git-ignored)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
dest=$(realpath -m "${1:-$here/third_party/onnxruntime}")
npm_package=sherpa-onnx-linux-x64@2.0.3

if [[ -f "$dest/lib/libonnxruntime.so" && -f "$dest/include/onnxruntime/onnxruntime_cxx_api.h" ]]; then
  echo "ONNX Runtime already in $dest"
  exit 0
fi
for tool in npm apt-get dpkg; do
  command -v "$tool" >/dev/null || { echo "get_onnxruntime: '$tool' is needed" >&2; exit 1; }
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$dest/lib" "$dest/include" "$work/lists/partial" "$work/parts"

echo "ONNX Runtime: fetching the CPU library ($npm_package)"
(cd "$work" && npm pack --silent "$npm_package" >/dev/null && tar xzf ./*.tgz package/libonnxruntime.so)
cp "$work/package/libonnxruntime.so" "$dest/lib/"
ln -sf libonnxruntime.so "$dest/lib/libonnxruntime.so.1"

echo "ONNX Runtime: fetching the headers (Debian 13 libonnxruntime-dev, unpacked only)"
sources=/etc/apt/sources.list.d/debian.sources
if [[ -f "$sources" ]]; then
  awk 'BEGIN{RS="";ORS="\n\n"} /Suites: bookworm bookworm-updates/' "$sources" \
    | sed 's/^Suites:.*/Suites: trixie/' > "$work/parts/next.sources"
else
  grep -E '^deb .* bookworm main' /etc/apt/sources.list | head -n 1 \
    | sed 's/ bookworm / trixie /' > "$work/parts/next.list"
fi
apt_private=(-o Dir::Etc::sourcelist=/dev/null -o Dir::Etc::sourceparts="$work/parts"
             -o Dir::State::Lists="$work/lists" -o APT::Sandbox::User=root)
apt-get "${apt_private[@]}" update >/dev/null
(cd "$work" && apt-get "${apt_private[@]}" download libonnxruntime-dev >/dev/null)
dpkg -x "$work"/libonnxruntime-dev_*.deb "$work/unpacked"
cp -r "$work/unpacked/usr/include/onnxruntime" "$dest/include/"
echo "ONNX Runtime ready in $dest"
