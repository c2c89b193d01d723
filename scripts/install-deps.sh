#!/usr/bin/env bash
# Installs every Debian 12 package GearRattle needs to build, test and run.
# Idempotent: packages already present are skipped, so a second run does nothing
# (and does not even refresh the apt lists).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # core numerics
  libeigen3-dev libsundials-dev
  # service
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libspdlog-dev libsqlite3-dev libssl-dev libcli11-dev nlohmann-json3-dev
  # /metrics (Prometheus text exposition)
  libcpp-httplib-dev
  # shared cache for several replicas (and the scale-out tests' Redis)
  libhiredis-dev redis-server
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # fault and access tests: TLS certificates made in the test, tmpfs/netns helpers
  openssl util-linux mount iproute2
  # fuzzing (clang with libFuzzer's runtime) and static checks
  clang-14 libclang-rt-14-dev clang-tidy-14
  # python client and figures
  python3 python3-grpcio python3-protobuf python3-numpy python3-matplotlib python3-pytest
  # installing the Python package offline (pip install --no-build-isolation client/python)
  python3-pip python3-setuptools python3-wheel
  # deployment file checks (tests/deploy)
  python3-yaml
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
