#!/usr/bin/env bash
# Install every Debian package transeg needs to build, test and run, then the pinned npm
# packages of view/web (three.js, embedded into the view pages at build time).
# Safe to re-run. Needs root (or sudo) and Debian 12 package names.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config clang libclang-rt-14-dev
  libsqlite3-dev sqlite3
  libflann-dev liblz4-dev
  libopenmesh-dev
  libglpk-dev
  libopenblas-dev
  libarchive-dev
  libembree-dev
  python3-numpy python3-pytest
  chromium
)
# node and npm: Debian's nodejs (with its npm) unless an npm is already installed.
command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# view/web: `npm ci` from package-lock.json, unless what is installed is what the lock names.
web="$(dirname "$0")/../view/web"
if cmp -s "$web/package-lock.json" "$web/node_modules/.transeg-lock.json"; then
  echo "install-deps: view/web npm packages already installed"
else
  echo "install-deps: npm ci in view/web"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$web/package-lock.json" "$web/node_modules/.transeg-lock.json"
fi
