#!/usr/bin/env bash
# One-time set-up on a fresh machine, safe and quick to re-run (nothing is installed twice): the
# Mesa EGL libraries (if missing), a virtual environment in .venv with cloudbake installed
# (editable) and, with --test, the test tools. Used by the README's two commands and by CI.
# Each step is one line below; a new one goes beside them.
set -euo pipefail
cd "$(dirname "$0")/.."

want_tests=0
[ "${1:-}" = "--test" ] && want_tests=1

bash tools/mesa-egl.sh  # installs only what is missing; without root, says what to run

find_python() {
  for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
      echo "$candidate"; return 0
    fi
  done
  echo "setup: cloudbake needs Python >= 3.11" >&2; return 1
}
# Only a missing venv needs a Python found (pyenv's shims take a second or more per name).
if [ ! -x .venv/bin/python ]; then
  python=$(find_python)
  "$python" -m venv .venv
fi
extras="chart,many,textures"
[ "$want_tests" = 1 ] && extras="test,chart,many,textures"
stamp=".venv/.cloudbake-$(sha256sum pyproject.toml | cut -c1-16)-$extras"
if [ ! -f "$stamp" ]; then
  echo "setup: installing cloudbake and its dependencies into .venv" >&2
  .venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
  # The checkout's bytecode, once: where PYTHONDONTWRITEBYTECODE is set, every command would
  # otherwise compile cloudbake's ~150 modules again as it starts (~0.1 s each run).
  .venv/bin/python -m compileall -q cloudbake cli >/dev/null
  .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[$extras]"
  rm -f .venv/.cloudbake-* && touch "$stamp"
fi
if [ "$want_tests" = 1 ]; then bash tools/node-tools.sh; fi
[ ! -f tools/browser.sh ] || bash tools/browser.sh "$([ "$want_tests" = 1 ] && echo --test)"
