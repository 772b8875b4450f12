#!/usr/bin/env bash
# Installs every Debian package grconv-edge needs. Idempotent; silent when all is present.
# GRCONV_INSTALL_TRAINING=1 also installs LibTorch (large) for `grconv train`.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache
  libeigen3-dev
  libopencv-dev libopencv-contrib-dev
  cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev libxnnpack-dev libpthreadpool-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev
  libzip-dev zipcmp zipmerge ziptool
  iproute2
  python3  # scripts/soak.sh summarises its samples
  clang libclang-rt-14-dev  # fuzz/ (scripts/fuzz.sh): clang with libFuzzer
  clang-format  # scripts/format_check.sh
  python3-rosidl  # scripts/rosidl_check.py: the DDS IDL against the ROS 2 .msg files (rosidl_adapter, rosidl_parser)
  rosidl-generator-c-cpp librosidl-runtime-c-cpp-dev  # tests/ros2: ROS 2's C++ generator on ros2/grconv_msgs
  llvm-14  # llvm-mca: the static cycle model of the NEON kernels (scripts/arm_estimate.sh)
  # ROS 1 (drivers/ros1: a real Baxter through its SDK's topics): roscpp, the message generators, and for
  # the tests and `./run demo --robot ros1` a real roscore and rostopic
  libroscpp-dev libstd-msgs-dev libsensor-msgs-dev python3-gencpp python3-genmsg python3-genpy
  ros-core python3-rostopic python3-sensor-msgs
  faketime  # tests/faults: a grasp publisher whose clock runs ahead (libfaketime)
  # ROS 1 visuals (--ros1-publish: drivers/ros1/visuals): RViz's message types, and rospy/tf2_ros for their tests
  libvisualization-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev
  python3-rospy python3-visualization-msgs python3-geometry-msgs python3-tf2-ros python3-tf2-msgs python3-std-msgs
  rviz xvfb imagemagick  # scripts/rviz_screenshot.sh (./run test all): RViz 1.14 under Xvfb, captured by `import`
)
if [[ "${GRCONV_INSTALL_TRAINING:-0}" == 1 ]]; then
  packages+=(libtorch-dev libopenblas0-pthread)
fi
if [[ "${GRCONV_INSTALL_CROSS:-0}" == 1 ]]; then
  # mmdebstrap: the arm64 sysroot of the edge node (scripts/arm64_sysroot.sh)
  packages+=(g++-aarch64-linux-gnu qemu-user-static googletest mmdebstrap)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq >/dev/null
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
