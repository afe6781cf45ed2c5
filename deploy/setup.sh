#!/usr/bin/env bash
# Installs every Debian package amdtdc needs (only those missing; safe to run again) and builds
# Release into build/ (executables in build/bin/). Extra CMake flags: AMDTDC_CMAKE_ARGS.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libyaml-cpp-dev libcli11-dev
  gnuplot-nox rt-tests python3 curl
  iproute2 util-linux systemd
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  nlohmann-json3-dev libsodium-dev libboost-dev libssl-dev
  chromium
)
# Node.js and npm come with the machine image; Debian's, where they do not.
command -v npm >/dev/null || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# The dashboard page's packages (uPlot) and its test clients, exactly as web/package-lock.json
# pins them; again only when the lock file changed since the last install.
stamp=web/node_modules/.amdtdc-lock.sha256
if [[ ! -f "$stamp" ]] || ! sha256sum --status -c "$stamp" 2>/dev/null; then
  echo "setup: npm ci in web/"
  (cd web && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  sha256sum web/package-lock.json >"$stamp"
fi

# CI builds with -Werror; elsewhere the build keeps the setting it has (default off), so that
# running a script without CI does not reconfigure and rebuild everything.
werror=()
[[ "${CI:-}" == "true" ]] && werror=(-DAMDTDC_WERROR=ON)
# shellcheck disable=SC2086
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${werror[@]}" \
  ${AMDTDC_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
