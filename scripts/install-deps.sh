#!/usr/bin/env bash
# Installs every Debian 12 package Lvio-Fusion builds, tests and runs with. Run as root.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libceres-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  libopencv-dev libgeographiclib-dev libpcl-dev
  librosbag-dev libsensor-msgs-dev pluginlib-dev libclass-loader-dev librcpputils-dev librcutils-dev
  libament-index-cpp-dev
  python3 python3-numpy python3-matplotlib
  clang libclang-rt-14-dev  # scripts/fuzz.sh: clang++, libFuzzer and clang's sanitizer runtimes
)
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${packages[@]}"
