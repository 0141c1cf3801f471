#!/usr/bin/env bash
# Installs what slamlab needs on Debian 12 (as root, or with sudo) and builds it.
# Usage: scripts/setup.sh [--no-build] [--sanitize]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config ninja-build
  libeigen3-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libcairo2-dev zlib1g-dev libdeflate-dev libosmesa6-dev libegl-dev libegl-mesa0 libgl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  fonts-dejavu-core ffmpeg chromium poppler-utils clang-format
  # Text layout of the PDF reports (render/pdf_document.hpp)
  libpango1.0-dev
  # clang with its libFuzzer and sanitizer runtimes, and llvm-symbolizer: scripts/fuzz.sh
  clang libclang-rt-14-dev llvm
  # The Python module (python/), its tests and the example notebook (examples/)
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  jupyter-nbconvert python3-ipykernel python3-nbclient python3-nbformat
  # Shards run by GNU parallel and by a one-node Slurm (tests/app/test_sweep.cpp, test_cluster.cpp)
  parallel slurm-wlm
  # The smoother `graph` (src/graph): Ceres, with SuiteSparse's sparse Cholesky
  libceres-dev
  # Netlib's reference BLAS and LAPACK, chosen below in place of ATLAS (which libceres-dev
  # pulls in): ATLAS picks its kernels by the alignment of the arrays it is given, so the
  # smoother's marginal covariances differed in the last bits between identical runs.
  libblas3 liblapack3
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# Same seed, same bytes: the reference BLAS and LAPACK (see the package list) for every program
# that loads libblas.so.3 and liblapack.so.3 (Debian's alternatives; undo with
# `update-alternatives --auto libblas.so.3-x86_64-linux-gnu` and the same for liblapack).
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || gcc -dumpmachine)
for lib in blas lapack; do
  target=/usr/lib/$multiarch/$lib/lib$lib.so.3
  current=$(readlink -f "/usr/lib/$multiarch/lib$lib.so.3" 2>/dev/null || true)
  if [ -e "$target" ] && [ "$current" != "$(readlink -f "$target")" ]; then
    SUDO=""
    [ "$(id -u)" = 0 ] || SUDO="sudo"
    $SUDO update-alternatives --quiet --set "lib$lib.so.3-$multiarch" "$target"
  fi
done

[ "${1:-}" = "--no-build" ] && exit 0

build_dir=build
extra=()
if [ "${1:-}" = "--sanitize" ]; then
  build_dir=build-asan
  # The benchmarks are not run under the sanitizers: skip building them; no -march=native
  # either (a fifth less compile time, and speed is not measured there).
  extra=(-DSLAMLAB_SANITIZE=ON -DSLAMLAB_BUILD_BENCH=OFF -DSLAMLAB_NATIVE=OFF)
fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${extra[@]}"
cmake --build "$build_dir" -j "$(nproc)"
# The Python module into the folder Debian's python3 searches (/usr/local/lib/python3.X/
# dist-packages), so `python3 -c "import slamlab"` works from anywhere.
if [ "$build_dir" = build ] && [ -f build/python/slamlab/__init__.py ]; then
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO cmake --install build --component python
fi
