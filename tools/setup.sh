#!/usr/bin/env bash
# One-time set-up on a fresh machine, safe to re-run: the Mesa EGL libraries (if missing), a
# virtual environment in .venv with cloudbake installed (editable) and, with --test, the test
# tools. Used by the README's two commands and by CI.
set -euo pipefail
cd "$(dirname "$0")/.."

want_tests=0
[ "${1:-}" = "--test" ] && want_tests=1

have_egl() {
  ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1' &&
    ldconfig -p 2>/dev/null | grep -q 'libEGL_mesa.so.0' &&
    { ls /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so 2>/dev/null | grep -q .; }
}
if ! have_egl; then
  pkgs="libegl1 libegl-mesa0 libgl1-mesa-dri"
  echo "setup: installing the Mesa EGL libraries ($pkgs)" >&2
  if [ "$(id -u)" = 0 ]; then sudo=""; elif command -v sudo >/dev/null; then sudo="sudo"; else
    echo "setup: not root and no sudo; run: apt-get install -y $pkgs" >&2; exit 1
  fi
  $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $pkgs >/dev/null
fi

python=""
for candidate in python3.13 python3.12 python3.11 python3; do
  if command -v "$candidate" >/dev/null &&
     "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    python=$candidate; break
  fi
done
[ -n "$python" ] || { echo "setup: cloudbake needs Python >= 3.11" >&2; exit 1; }

[ -x .venv/bin/python ] || "$python" -m venv .venv
extras="chart,many"
[ "$want_tests" = 1 ] && extras="test,chart,many"
stamp=".venv/.cloudbake-$(sha256sum pyproject.toml | cut -c1-16)-$extras"
if [ ! -f "$stamp" ]; then
  echo "setup: installing cloudbake and its dependencies into .venv" >&2
  .venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
  .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[$extras]"
  rm -f .venv/.cloudbake-* && touch "$stamp"
fi
if [ "$want_tests" = 1 ]; then bash tools/node-tools.sh; fi
