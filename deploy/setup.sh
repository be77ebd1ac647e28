#!/usr/bin/env bash
# Installs the Debian packages EVOLVE needs (only the missing ones; a no-op when all are
# there), raises the UDP receive buffer limit for LCM, and builds into build/.
#   deploy/setup.sh            install + configure + build (everything, the tests included)
#   deploy/setup.sh --runtime  install + configure + build the programs only (evolve and the
#                              four role processes: what deploy/main_job.sh runs; the tests'
#                              binaries are a third of the build's CPU time)
#   deploy/setup.sh --no-build install only
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${EVOLVE_BUILD_DIR:-$here/build}"
build=yes
case "${1:-}" in
  "") targets=() ;;
  --no-build) build=no ;;
  --runtime) targets=(--target evolve evolve-actor evolve-critic evolve-learner evolve-coordinator) ;;
  *) echo "setup: unknown option '$1' (accepted: --runtime, --no-build, or none)" >&2; exit 2 ;;
esac

# default-jre: lcm-spy's window (the headless JRE has no AWT); xvfb and tesseract-ocr: the
# test that opens it on a virtual display and reads its field view; chromium: the test that
# loads `evolve monitor --http` in a real browser.
packages=(build-essential cmake pkg-config
  liblcm-dev liblcm-bin liblcm-java libjchart2d-java libglib2.0-dev
  libmujoco-dev libqhull-dev libeigen3-dev libopencv-dev libsodium-dev
  libegl-dev libegl-mesa0 libgl-dev libgl1-mesa-dri
  libhdf5-dev nlohmann-json3-dev libcpp-httplib-dev
  libgtest-dev libbenchmark-dev default-jdk-headless default-jre xvfb tesseract-ocr chromium
  iproute2 iptables clang gnuplot-nox
  slurmctld slurmd slurm-client munge)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# LCM over UDP multicast drops large bursts unless the kernel allows big receive buffers.
if [ "$(cat /proc/sys/net/core/rmem_max 2>/dev/null || echo 0)" -lt 16777216 ]; then
  if [ "$(id -u)" -eq 0 ]; then sysctl -q -w net.core.rmem_max=16777216 || true
  else echo "setup: note: run 'sudo sysctl -w net.core.rmem_max=16777216' for reliable LCM" >&2; fi
fi

[ "$build" = no ] && exit 0
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build_dir" -j"$(nproc)" "${targets[@]}"
