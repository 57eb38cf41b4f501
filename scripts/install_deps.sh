#!/usr/bin/env bash
# Installs what mmsim needs to build and test on Debian 12, with apt, when it is missing.
# Idempotent: packages already present are skipped. Needs root (or sudo). With --tools, also
# the cache checkers and quick-look renderers (scripts/check_caches.py, paraview_render.py,
# render_frame.py); python3-paraview is what provides pvpython on Debian 12.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libopenvdb-dev libboost-iostreams-dev libblosc-dev libtbb-dev libhdf5-dev hdf5-tools
  libeigen3-dev libcli11-dev nlohmann-json3-dev libspdlog-dev catch2
  glmark2-data  # the Stanford bunny (models/bunny.obj), for mesh sources
  slurm-wlm munge  # tests/slurm_test.sh starts its own single-node Slurm
  blender ffmpeg python3-h5py python3-pil  # scripts/render_preview.sh and its test
)
[ "${1:-}" = "--tools" ] && packages+=(python3-openvdb python3-matplotlib paraview python3-paraview xvfb)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
