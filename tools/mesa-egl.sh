#!/usr/bin/env bash
# The Mesa EGL libraries a headless bake needs: checked without touching anything, installed
# only when one is missing (as root, or through sudo), else the one apt command is printed and
# the exit status is 1. Present libraries never stop the set-up.
#
# A library counts as present when its file is in a folder the dynamic loader searches: those
# `ldconfig -p` lists (/sbin is often not on an ordinary user's PATH, so it is looked for there
# too), LD_LIBRARY_PATH, and the usual ones of Debian/Ubuntu multiarch, Fedora, Arch and
# Alpine. No pipelines: under `set -o pipefail` a missing path or an early-exiting grep would
# turn a present library into a missing one.
#
# For tests (fake layouts, nothing on the machine touched or installed):
#   CLOUDBAKE_LDCONFIG  the ldconfig to ask (default: the one on PATH, /sbin or /usr/sbin)
#   CLOUDBAKE_LIBDIRS   colon-separated folders, instead of the usual ones and LD_LIBRARY_PATH
#   CLOUDBAKE_UID       the user id to act as (default: id -u)
#   CLOUDBAKE_SUDO      the sudo to use; empty: none (default: sudo on PATH, if any)
#   --check             print the Debian packages of the missing libraries (nothing: all there)
set -euo pipefail

# file (relative to a library folder) → the Debian/Ubuntu package that ships it
files=(libEGL.so.1 libEGL_mesa.so.0 dri/swrast_dri.so)
packages=(libegl1 libegl-mesa0 libgl1-mesa-dri)

ldconfig_dirs() {
  local ldconfig=${CLOUDBAKE_LDCONFIG:-}
  if [ -z "$ldconfig" ]; then
    for candidate in "$(command -v ldconfig || true)" /sbin/ldconfig /usr/sbin/ldconfig; do
      if [ -n "$candidate" ] && [ -x "$candidate" ]; then ldconfig=$candidate; break; fi
    done
  fi
  [ -n "$ldconfig" ] || return 0
  local listing line path
  listing=$("$ldconfig" -p 2>/dev/null) || return 0
  while IFS= read -r line; do
    case $line in *" => "*) path=${line##* => }; echo "${path%/*}" ;; esac
  done <<<"$listing"
}

library_dirs() {
  ldconfig_dirs
  local extra
  if [ "${CLOUDBAKE_LIBDIRS+set}" = set ]; then
    extra=$CLOUDBAKE_LIBDIRS
  else
    shopt -s nullglob
    local usual=(/usr/lib/*-linux-gnu* /lib/*-linux-gnu* /usr/lib64 /lib64 /usr/lib /lib
                 /usr/local/lib)
    shopt -u nullglob
    extra="${LD_LIBRARY_PATH:-}:$(IFS=:; echo "${usual[*]}")"
  fi
  local dir
  IFS=: read -r -a dirs <<<"$extra"
  for dir in "${dirs[@]}"; do [ -n "$dir" ] && echo "$dir"; done
  return 0
}

missing_packages() {
  local dirs=() dir i found missing=()
  while IFS= read -r dir; do dirs+=("$dir"); done < <(library_dirs)
  for i in "${!files[@]}"; do
    found=0
    for dir in "${dirs[@]}"; do
      if [ -e "$dir/${files[$i]}" ]; then found=1; break; fi
    done
    [ "$found" = 1 ] || missing+=("${packages[$i]}")
  done
  echo "${missing[*]}"
}

missing=$(missing_packages)
if [ "${1:-}" = "--check" ]; then echo "$missing"; exit 0; fi
[ -z "$missing" ] && exit 0

command="apt-get install -y $missing"
uid=${CLOUDBAKE_UID:-$(id -u)}
sudo=${CLOUDBAKE_SUDO-$(command -v sudo || true)}
if [ "$uid" = 0 ]; then
  sudo=""
elif [ -z "$sudo" ]; then
  echo "setup: the Mesa EGL libraries are missing and this is not root (no sudo); run as root:" >&2
  echo "  $command" >&2
  exit 1
fi
if ! command -v apt-get >/dev/null; then
  echo "setup: the Mesa EGL libraries are missing (Debian names: $missing); install Mesa's" \
       "EGL and its swrast DRI driver with this system's package manager" >&2
  exit 1
fi
echo "setup: installing the Mesa EGL libraries ($missing)" >&2
if ! { $sudo apt-get update -qq &&
       $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing >/dev/null; }; then
  echo "setup: installing failed; run as root: $command" >&2
  exit 1
fi
