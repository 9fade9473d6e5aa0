#!/usr/bin/env bash
# Installs every build, test and run dependency from Debian's packages.
# Non-interactive and safe to re-run. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  ninja-build  # .ci/run's sanitizer build
  libceres-dev libeigen3-dev libsuitesparse-dev
  libblas3 liblapack3  # the reference BLAS/LAPACK every binary runs on (CMakeLists.txt)
  libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  libboost-dev  # header-only Boost.Odeint: `ttc verify` propagates with it
  gnuplot-nox  # `ttc plot` (pngcairo terminal)
  python3 python3-scipy  # independent Matrix Market reader in the tests
  coinor-libipopt-dev  # `ttc solve --solver ipopt` (IPOPT 3.11 with MUMPS)
  clang libclang-rt-14-dev  # libFuzzer and the sanitizer runtimes (a Recommends of clang)
  slurm-wlm munge  # `ttc batch --backend slurm` and its tests (scripts/slurm-local.sh)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
