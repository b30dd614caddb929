#!/usr/bin/env bash
# Installs the Debian 12 packages beliefguard builds, tests and benchmarks with.
# Safe to run any number of times: apt-get skips what is already installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev          # belief vectors, sparse T and O
  libyaml-cpp-dev        # safety spec files
  libcli11-dev           # the beliefguard command line
  nlohmann-json3-dev     # reading reference traces in tests
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools  # Fast DDS 2.9 transport, its IDL generator
  cyclonedds-dev cyclonedds-tools                          # Cyclone DDS 0.10 transport, idlc, ddsperf
  libspdlog-dev                                            # one logger per service process
  libssl-dev openssl                                       # beliefguard keys (libcrypto); tests verify with openssl
  iproute2                                                 # ip netns: the multi-host runs (deploy/netns)
  clang-format clang-tidy                                  # the house style, checked in CI
  clang libclang-rt-14-dev                                 # libFuzzer and its runtime (scripts/fuzz.sh)
  tshark                                                   # the capture test: no payload in clear under --secure
)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
