#!/usr/bin/env bash
# Installs the Debian 12 packages gtbench builds with, only those missing.
# Needs root (or sudo) when something is missing; a no-op otherwise.
set -euo pipefail
packages=(
  g++ cmake ninja-build pkg-config openssl
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libabsl-dev
  libeigen3-dev libsqlite3-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfast-float-dev
  libpcl-dev libdraco-dev libtbb-dev libyaml-cpp-dev
  libpq-dev libpqxx-dev postgresql-15
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
