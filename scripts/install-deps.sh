#!/usr/bin/env bash
# Installs every package myxo needs to build, test and make movies (Debian 12).
# Runs as root, or through sudo when not root. Idempotent: skips what is there.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev            # linear algebra: state arrays, small dense solves
  libosmesa6-dev           # off-screen OpenGL (llvmpipe): rendering with no GPU, no display
  libopencv-dev libopencv-contrib-dev  # video encoding (VideoWriter/FFmpeg), images, freetype text
  fonts-dejavu-core        # the font for labels (µm needs a real UTF-8 font)
  libhdf5-dev              # H5MD trajectories
  libcli11-dev             # the command line
  doctest-dev              # tests
  libtomlplusplus-dev      # scenario files, with line/column errors
  nlohmann-json3-dev       # summary.json and analysis.json
  gnuplot-nox              # PNG plots of analysis time series
  ffmpeg                   # OpenCV's FFmpeg backend; ffprobe for checking movies
  python3-mdanalysis python3-h5py  # CTest `mdanalysis`; test_reader builds malformed trajectories with h5py
  clang libclang-rt-14-dev libomp-14-dev  # scripts/test.sh's fuzz stage: libFuzzer, ASan/UBSan runtimes, OpenMP for clang
  chromium python3-pil     # CTest `gallery`: the page opened in headless Chromium; Pillow reads its screenshot
  procps                   # pgrep and free in CTest `slurm` (came only through other packages)
  slurm-wlm munge          # CTest `slurm`: a real single-node Slurm for `myxo sweep --slurm` (daemons started by the test)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
