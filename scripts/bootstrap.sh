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

# Debian packages, as root: apt-get update once, then the packages named
APT_UPDATED=
apt_install() {
  [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null || return 1
  if [ -z "$APT_UPDATED" ]; then
    apt-get update -q >/dev/null || die "apt-get update failed; check the Debian package mirror"
    APT_UPDATED=1
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "$@" >/dev/null
}

# 2. libusb-1.0-0, needed by open3d at import time
if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1\.0\.so\.0'; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    say "installing the system library libusb-1.0-0 (needed by open3d)"
    apt_install libusb-1.0-0 || die "could not install libusb-1.0-0; run: apt-get install -y libusb-1.0-0"
  else
    die "the system library libusb-1.0-0 (needed by open3d) is missing; run: sudo apt-get install -y libusb-1.0-0"
  fi
fi

# 2b. a Java runtime, for the tests: they read the .sh3d files furnish writes with Sweet Home 3D's own
# reader (tests/java/ReadHome.java, run with the jar of the fetched sweethome3d package); furnish needs none
if ! command -v java >/dev/null; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    say "installing a Java runtime (default-jre-headless; the tests check .sh3d files with Sweet Home 3D's reader)"
    apt_install default-jre-headless || die "could not install default-jre-headless; run: apt-get install -y default-jre-headless"
  else
    say "WARNING: no java; the Sweet Home 3D tests need one: sudo apt-get install -y default-jre-headless"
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
# byte code of furnish's own modules, as a wheel install has it: an editable install compiles them on first
# import only where Python may write it (PYTHONDONTWRITEBYTECODE unset); uncompiled, each command spends
# ~0.2 s compiling (docs/design.md, "Start-up"). Quick when up to date.
"$VENV/bin/python" -m compileall -q shapesim index synthesis >/dev/null || die "could not compile furnish's modules (python -m compileall shapesim index synthesis)"
"$VENV/bin/python" -c 'import open3d' 2>/dev/null || die "open3d does not import; run: $VENV/bin/python -c 'import open3d' to see why"

# 4. npm packages, into the gitignored .node/, installed together in one npm call (an install of one
#    alone would prune the other): three.js, which the HTML page of an arrangement inlines (furnish arrange
#    --html; the version synthesis/three_modules.py names), and the Khronos glTF validator, which the tests
#    run on the GLB scenes furnish writes (scripts/gltf_validate.js)
GLTF_VALIDATOR=2.0.0-dev.3.10
THREE=$("$VENV/bin/python" -c 'from synthesis.three_modules import THREE_VERSION; print(THREE_VERSION)')
if ! "$VENV/bin/python" -c 'from synthesis.three_modules import three_dir; three_dir()' 2>/dev/null \
   || ! grep -qs "\"version\": \"$GLTF_VALIDATOR\"" .node/node_modules/gltf-validator/package.json; then
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    say "installing Node.js and npm (for three.js and the glTF validator)"
    apt_install nodejs npm || die "node and npm are missing; run: sudo apt-get install -y nodejs npm"
  fi
  say "installing three.js $THREE and the glTF validator $GLTF_VALIDATOR into .node/"
  npm install --prefix .node --no-save --no-audit --no-fund --loglevel=error "three@$THREE" \
      "gltf-validator@$GLTF_VALIDATOR" >/dev/null \
    || die "npm could not install three@$THREE and gltf-validator@$GLTF_VALIDATOR; check that the npm registry is reachable (npm config get registry)"
fi

# 5. headless Chromium, which the tests load the HTML page in (Debian's package)
if [ ! -x /usr/bin/chromium ] && [ -z "${FURNISH_CHROMIUM:-}" ]; then
  say "installing Chromium (the tests load the HTML page in it, headless)"
  apt_install chromium \
    || die "Chromium is missing; run: sudo apt-get install -y chromium (or set FURNISH_CHROMIUM to a Chromium executable)"
fi

# 6. the real data (fetched, verified, cached in $FURNISH_HOME or ~/.cache/furnish)
"$VENV/bin/furnish" data fetch --quiet
