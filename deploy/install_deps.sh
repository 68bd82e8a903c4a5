#!/usr/bin/env bash
# Installs every system package sowsim needs to build, test and benchmark (Debian). clang with
# its sanitizer and libFuzzer runtimes (libclang-rt-dev), OpenMP (libomp-dev) and llvm-symbolizer
# (llvm) serve tests/sanitize/run.sh and tests/fuzz/run_fuzz.sh; slurm-wlm and munge the real
# single-node Slurm of tests/integration/slurm_sweep_test.py (deploy/slurm/local_slurm.sh; the
# packages start no daemon); python3-yaml the Kubernetes manifest test; ccache lets the service
# sanitizer tree reuse the Release build's sim_core objects (deploy/test.sh).
# Idempotent: packages already present are skipped by apt-get; npm packages are only
# fetched when tests/browser/node_modules lacks one of them.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache
  libeigen3-dev libsqlite3-dev sqlite3 nlohmann-json3-dev libhdf5-dev hdf5-tools
  libcpp-httplib-dev libssl-dev openssl libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-h5py python3-numpy python3-yaml curl time procps
  chromium
  clang libclang-rt-dev libomp-dev llvm
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# Node.js may come from outside Debian (as on the development images); only add Debian's when absent.
if ! command -v npm >/dev/null 2>&1; then
  DEBIAN_FRONTEND=noninteractive ${SUDO:-} apt-get install -y --no-install-recommends nodejs npm
fi

root=$(cd "$(dirname "$0")/.." && pwd)
if [ -f "$root/tests/browser/package.json" ] && { [ ! -d "$root/tests/browser/node_modules/playwright-core" ] ||
   [ ! -d "$root/tests/browser/node_modules/@redocly/cli" ]; }; then
  (cd "$root/tests/browser" && npm install --no-audit --no-fund)
fi
