#!/usr/bin/env bash
# What `cloudbake view` needs beside Python: the pinned three.js (npm ci from
# cloudbake/view/package-lock.json into cloudbake/view/node_modules, git-ignored, shipped in
# the wheel) and, with --test, Chromium from the system packages for the headless tests.
# Without npm `view` says how to fix it; without Chromium the browser tests skip, saying why.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
view="$here/cloudbake/view"
if [ ! -f "$view/node_modules/three/build/three.module.js" ]; then
  if command -v npm >/dev/null 2>&1; then
    (cd "$view" && npm ci --silent --no-audit --no-fund >/dev/null) ||
      echo "browser: npm ci failed in $view; cloudbake view will say so" >&2
  else
    echo "browser: npm not found; cloudbake view needs three.js (npm ci in $view)" >&2
  fi
fi
[ "${1:-}" = "--test" ] || exit 0
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ]; then sudo=""; elif command -v sudo >/dev/null; then sudo="sudo"; else
    echo "browser: not root and no sudo; the browser tests will be skipped" \
      "(apt-get install -y chromium)" >&2
    exit 0
  fi
  echo "browser: installing Chromium (apt-get install chromium) for the page's tests" >&2
  { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
      $sudo apt-get install -y -qq chromium >/dev/null; } ||
    echo "browser: apt-get install chromium failed; the browser tests will be skipped" >&2
fi
