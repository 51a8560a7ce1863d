#!/usr/bin/env bash
# Set up furnish on a fresh machine: system library, virtual environment,
# packages, real data. Safe to run again: each step is skipped when done.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
VENV=.venv
STAMP=$VENV/.furnish-installed

say() { printf 'furnish setup: %s\n' "$*"; }
die() { printf 'furnish setup: ERROR: %s\n' "$*" >&2; exit 1; }

# 1. Python 3.11+
command -v "$PY" >/dev/null || die "python3 not found; install Python 3.11 or newer (or set PYTHON=/path/to/python3.11)"
"$PY" -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
  || die "Python 3.11+ is needed, found $("$PY" --version 2>&1); set PYTHON=/path/to/python3.11"

# 2. libusb-1.0-0, needed by open3d at import time
if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1\.0\.so\.0'; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    say "installing the system library libusb-1.0-0 (needed by open3d)"
    apt-get update -q >/dev/null || die "apt-get update failed; check the Debian package mirror"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q libusb-1.0-0 >/dev/null \
      || die "could not install libusb-1.0-0; run: apt-get install -y libusb-1.0-0"
  else
    die "the system library libusb-1.0-0 (needed by open3d) is missing; run: sudo apt-get install -y libusb-1.0-0"
  fi
fi

# 3. virtual environment and packages (redone only when pyproject.toml changes)
if [ ! -x "$VENV/bin/python" ]; then
  say "creating the virtual environment $VENV"
  "$PY" -m venv "$VENV" || die "could not create $VENV (on Debian: apt-get install python3-venv)"
fi
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
have=$(cat "$STAMP" 2>/dev/null || true)
if [ "$want" != "$have" ] || ! "$VENV/bin/python" -c 'import synthesis, index, shapesim' 2>/dev/null; then
  say "installing furnish and its dependencies into $VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
  "$VENV/bin/python" -m pip install -q -e '.[test]' \
    || die "pip could not install the dependencies; check that the package index is reachable (pip config list)"
  echo "$want" > "$STAMP"
fi
"$VENV/bin/python" -c 'import open3d' 2>/dev/null || die "open3d does not import; run: $VENV/bin/python -c 'import open3d' to see why"

# 4. the Khronos glTF validator (npm package gltf-validator, into the gitignored .node/): the tests run it
#    on the GLB scenes furnish writes (scripts/gltf_validate.js)
GLTF_VALIDATOR=2.0.0-dev.3.10
if ! grep -qs "\"version\": \"$GLTF_VALIDATOR\"" .node/node_modules/gltf-validator/package.json; then
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
      say "installing node and npm (for the glTF validator the tests run)"
      apt-get update -q >/dev/null || die "apt-get update failed; check the Debian package mirror"
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends nodejs npm >/dev/null \
        || die "could not install nodejs and npm; run: apt-get install -y nodejs npm"
    else
      die "node and npm (for the glTF validator the tests run) are missing; run: sudo apt-get install -y nodejs npm"
    fi
  fi
  say "installing the glTF validator (npm gltf-validator $GLTF_VALIDATOR) into .node/"
  npm install --prefix .node --no-save --no-audit --no-fund "gltf-validator@$GLTF_VALIDATOR" >/dev/null \
    || die "npm could not install gltf-validator; check that the npm registry is reachable (npm config get registry)"
fi

# 5. the real data (fetched, verified, cached in $FURNISH_HOME or ~/.cache/furnish)
"$VENV/bin/furnish" data fetch --quiet
