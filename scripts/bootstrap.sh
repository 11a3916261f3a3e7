#!/usr/bin/env bash
# Installs the Debian 12 packages the build, the tests and the demo need. Idempotent: only what is
# missing is installed, and apt-get update runs only then. Needs root (or sudo) for the install.
set -euo pipefail

packages=(
  cmake ninja-build g++ make pkg-config         # host build
  libeigen3-dev                                 # fixed-size linear algebra (host and board)
  googletest libgtest-dev libgmock-dev          # unit and loop tests
  libbenchmark-dev                              # host benchmarks
  libcli11-dev                                  # command lines of the host programs
  libtomlplusplus-dev                           # scenario and gain files (TOML)
  nlohmann-json3-dev                            # the simulator's JSON summaries
  libfmt-dev                                    # formatted tables and messages of the host programs
  gcc-arm-none-eabi binutils-arm-none-eabi      # STM32F405 cross build
  libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
  gnuplot-nox                                   # plots of the simulator
  python3-can python3-canmatrix                 # CAN: the DBC checked against the codec (Debian's /usr/bin/python3)
  libcpp-httplib-dev libjs-dygraphs             # comanip-can scope: its HTTP server, its plots
  chromium                                      # the scope's page tested in a headless browser
  qemu-system-arm                               # emulated-target tests (netduinoplus2)
  clang-14 libclang-rt-14-dev libfuzzer-14-dev  # fuzz harnesses (tests/fuzz): libFuzzer, ASan, UBSan runtimes
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "bootstrap: all ${#packages[@]} packages present"
  exit 0
fi

echo "bootstrap: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
