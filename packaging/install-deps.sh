#!/usr/bin/env bash
# Installs, with apt-get, the Debian 12 packages Voxplore needs that are not yet installed.
# Idempotent: a second run installs nothing and does not touch the package lists.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  qt6-base-dev            # the desktop application
  libglm-dev              # vector maths
  libopenimageio-dev      # image files and TIFF stacks
  libhdf5-dev             # HDF5 volumes
  libnetcdf-dev           # NetCDF volumes: Unidata's reference library reads every variant
                          # (classic, 64-bit offset, CDF5, NetCDF-4 on HDF5 with its filters)
  libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev              # oneTBB: parallel loops
  libhwy-dev              # Google Highway: portable SIMD with runtime dispatch
  zlib1g-dev              # gzip encodings (NRRD, NIfTI), zlib blocks of VTK .vti files
  libexpat1-dev           # expat, the well-kept XML parser: VTK ImageData (.vti) files
  libgdcm-dev             # GDCM: DICOM series, with its JPEG, JPEG-LS, JPEG 2000 and RLE codecs
  nlohmann-json3-dev      # JSON for sessions and transfer functions in the Qt-free renderer
  xvfb xauth              # GUI tests under a virtual X server
  clang-14 libclang-rt-14-dev  # libFuzzer targets (preset fuzz)
  clang-format-14         # the formatting check of the test command
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are installed."
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
