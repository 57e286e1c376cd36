#!/usr/bin/env bash
# Installs what sortie needs from Debian 12's archive (as root, non-interactive, idempotent),
# then configures and builds it in ./build. Extra arguments go to the CMake configure step.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config ccache git
  libboost-dev libboost-program-options-dev
  libeigen3-dev libbullet-dev libfcl-dev liboctomap-dev libtomlplusplus-dev
  libsqlite3-dev sqlite3
  nlohmann-json3-dev libssl-dev  # app/trials: JSON read back from the database, SHA-256 (EVP, also MAVLink signing)
  zlib1g-dev  # app/trials: the trial samples' BLOBs; app/cli: MCAP CRC-32 (issue 21)
  libgtest-dev libgmock-dev libbenchmark-dev
  coinor-libipopt-dev  # tests/peer: the Ipopt peer of the DDP MPC (optional at build time)
  libmujoco-dev  # tests/peer/mujoco: the MuJoCo physics peer of world/ (optional at build time)
  libopencv-dev libopencv-contrib-dev  # hw/camera: VideoCapture, calib3d, cv::aruco (~650 MB)
  graphviz
  linux-perf  # tests/bench/trial_profile.sh: a trial's CPU breakdown by part (issue 22)
  clang libclang-rt-14-dev  # scripts/sanitize.sh: clang's UBSan build and libFuzzer
  chromium chromium-driver       # tests/peer/console: the browser test (playwright-core)
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

build_dir=${SORTIE_BUILD_DIR:-build}
jobs=${SORTIE_JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
cmake --build "$build_dir" -j "$jobs"
