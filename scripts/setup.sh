#!/usr/bin/env bash
# Installs the Debian packages the build, the tests and the reports need, and nothing when all are
# present. Non-interactive; safe to run again.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libjs-chart.js
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libhdf5-dev hdf5-tools libsqlite3-dev
  nlohmann-json3-dev libcpp-httplib-dev libssl-dev zlib1g-dev libgtest-dev libcli11-dev
  clang-format
  python3 python3-numpy python3-h5py python3-matplotlib python3-jsonschema python3-requests
  python3-meshio
  chromium chromium-driver python3-selenium
  openmpi-bin libopenmpi-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
