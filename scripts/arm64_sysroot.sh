#!/usr/bin/env bash
# Builds the arm64 sysroot the aarch64 edge node is compiled against and runs in under qemu: Debian 12's own
# arm64 packages of OpenCV (the five modules we link), Cyclone DDS, libzip and yaml-cpp, with their
# dependencies, unpacked by mmdebstrap (--variant=extract: no maintainer scripts run, nothing is installed
# on this machine). Installing them through multiarch on the build machine is not possible: OpenCV's
# dependencies (GDAL and others) are not co-installable across architectures and apt would remove the amd64
# ones. Cached: rebuilt only when the package list changes.
#   scripts/arm64_sysroot.sh [DIR]     (default build/arm64-sysroot)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build/arm64-sysroot}
mirror=${GRCONV_DEBIAN_MIRROR:-http://deb.debian.org/debian}
packages=(
  libc6-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev libopencv-photo-dev
  cyclonedds-dev libzip-dev zipcmp zipmerge ziptool libyaml-cpp-dev  # libzip's CMake file names its tools
  libeigen3-dev nlohmann-json3-dev libcli11-dev  # header-only, so the cross build finds their CMake files here
)
stamp="$dir/.grconv-sysroot"
want="bookworm arm64 ${packages[*]}"
if [[ -f "$stamp" ]] && [[ "$(cat "$stamp")" == "$want" ]]; then
  exit 0
fi
if ! command -v mmdebstrap >/dev/null; then
  echo "arm64_sysroot: mmdebstrap is missing (GRCONV_INSTALL_CROSS=1 scripts/setup.sh installs it)" >&2
  exit 1
fi
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
rm -rf "$dir.tmp"
mkdir -p "$(dirname "$dir")"
start=$SECONDS
echo "arm64_sysroot: unpacking Debian 12 arm64 packages into $dir (a few hundred MB download)"
include=$(IFS=,; echo "${packages[*]}")
"${sudo_cmd[@]}" mmdebstrap --quiet --variant=extract --architectures=arm64 --mode=root --include="$include" \
  bookworm "$dir.tmp" "$mirror"
if [[ ${#sudo_cmd[@]} -gt 0 ]]; then "${sudo_cmd[@]}" chown -R "$(id -u):$(id -g)" "$dir.tmp"; fi
# --variant=extract runs no maintainer scripts, so the update-alternatives links that make BLAS and LAPACK
# (OpenCV's core needs both) visible under their sonames are missing: make them as dpkg would.
lib=$dir.tmp/usr/lib/aarch64-linux-gnu
for alt in blas/libblas.so.3 lapack/liblapack.so.3; do
  [[ -e "$lib/$(basename "$alt")" ]] || ln -s "$alt" "$lib/$(basename "$alt")"
done
rm -rf "$dir"
mv "$dir.tmp" "$dir"
echo "$want" >"$stamp"
echo "arm64_sysroot: done in $((SECONDS - start)) s ($(du -sh "$dir" | cut -f1))"
