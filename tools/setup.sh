#!/usr/bin/env bash
# Installs every Debian package that vmpc's build, tests and demo need.
# Idempotent: packages already installed are skipped; nothing is downloaded
# outside Debian's apt.  Run as root (or with sudo available).
#
#   tools/setup.sh            core build + tests
#   VMPC_WITH_ROS=ON tools/setup.sh   also the ROS 1 packages for the Sawyer
set -euo pipefail

packages=(
  # build
  cmake ninja-build g++ ccache pkg-config
  # libraries
  libtorch-dev libopenblas0-pthread libopencv-dev libeigen3-dev libhdf5-dev zlib1g-dev
  libspdlog-dev libcli11-dev libgtest-dev libtomlplusplus-dev
  libgloo-dev   # headers of the Gloo backend of LibTorch's c10d (distributed training)
  libmujoco-dev libqhull-dev
  # headless GL for MuJoCo (EGL surfaceless, OSMesa fallback)
  libegl-dev libgl-dev libopengl-dev libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 libosmesa6-dev
  # plots and inspection
  python3-matplotlib hdf5-tools python3-h5py   # h5py: the CLI test writes a data set back from Python
)
if [[ "${VMPC_WITH_ROS:-OFF}" == "ON" ]]; then
  packages+=(libroscpp-dev libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev
             libcv-bridge-dev python3-genmsg python3-gencpp python3-rosmaster)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "[setup] all ${#packages[@]} packages already installed"
else
  echo "[setup] installing ${#missing[@]} missing packages: ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "[setup] error: not root and no sudo; run as root" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Debian's LibTorch calls the system BLAS through the alternatives system; the
# reference BLAS is ~24x slower than OpenBLAS.  Point the alternatives at it.
arch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
for lib in libblas.so.3 liblapack.so.3; do
  cand=/usr/lib/$arch/openblas-pthread/$lib
  if [[ -e $cand ]] && command -v update-alternatives >/dev/null; then
    current=$(update-alternatives --query "$lib-$arch" 2>/dev/null | awk '/^Value:/{print $2}')
    if [[ "$current" != "$cand" ]]; then
      ${sudo_cmd[@]+"${sudo_cmd[@]}"} update-alternatives --set "$lib-$arch" "$cand" >/dev/null || true
    fi
  fi
done
echo "[setup] done"
