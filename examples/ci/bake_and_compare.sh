#!/usr/bin/env bash
# Bake every USD file in ASSETS into WORK/out/<asset>/ and compare it with GOLDEN/<asset>/.
#
#   examples/ci/bake_and_compare.sh [ASSETS] [GOLDEN] [WORK]     (defaults: clouds golden cloudbake-ci)
#
# Exit 0: every bake matches its golden. 1: a bake failed, differs, or has no golden (or a golden
# has no asset). 2: cloudbake could not run as asked (a usage error, or compare exit 3).
# CLOUDBAKE_UPDATE_GOLDENS=1 rewrites GOLDEN/<asset>/ from the new bakes instead of comparing:
# the explicit switch; review the change and commit it yourself.
# Options for `cloudbake bake` go in CLOUDBAKE_BAKE_OPTIONS (default "--frames 4 --tile 64": 16
# frames of 64 px, a 256x256 atlas, goldens of tens of KiB; an empty value bakes with
# cloudbake's own defaults, 4096x4096 atlases of megabytes). Extra options for
# `cloudbake compare` (e.g. "--fail 0.01") go in CLOUDBAKE_COMPARE_OPTIONS.
set -euo pipefail

assets=${1:-clouds}
golden=${2:-golden}
work=${3:-cloudbake-ci}
read -r -a compare_options <<<"${CLOUDBAKE_COMPARE_OPTIONS:-}"
read -r -a bake_options <<<"${CLOUDBAKE_BAKE_OPTIONS---frames 4 --tile 64}"

rm -rf "$work"
mkdir -p "$work/out" "$work/diffs" "$work/compare"

shopt -s nullglob
inputs=("$assets"/*.usd "$assets"/*.usda "$assets"/*.usdc)
if [ ${#inputs[@]} -eq 0 ]; then
  echo "no USD files (*.usd, *.usda, *.usdc) in $assets" >&2
  exit 2
fi

failed=()
for input in "${inputs[@]}"; do
  asset=$(basename "${input%.*}")
  if ! cloudbake bake "$input" -o "$work/out/$asset" --quiet "${bake_options[@]}"; then
    failed+=("$asset: bake failed")
    continue
  fi
  if [ "${CLOUDBAKE_UPDATE_GOLDENS:-0}" = 1 ]; then
    rm -rf "${golden:?}/$asset"
    mkdir -p "$golden"
    # Only what `cloudbake compare` judges: manifests, atlases and previews (not report.json,
    # particles.glb or particles.usda, which would only churn the repository).
    (cd "$work/out/$asset" && find . -type f \( -name atlas.json -o -name atlas.png \
      -o -name atlas.exr -o -name preview.png -o -name depth.exr -o -name depth.png \) \
      -print0) |
      while IFS= read -r -d '' file; do
        mkdir -p "$golden/$asset/$(dirname "$file")"
        cp "$work/out/$asset/$file" "$golden/$asset/$file"
      done
    echo "updated $golden/$asset"
    continue
  fi
  # A missing golden is a failure that cloudbake compare reports, never a silent pass.
  status=0
  cloudbake compare "$golden/$asset" "$work/out/$asset" --diff "$work/diffs/$asset" \
    "${compare_options[@]}" | tee "$work/compare/$asset.txt" || status=${PIPESTATUS[0]}
  case $status in
    0) ;;
    1) failed+=("$asset: differs from $golden/$asset (see $work/compare/$asset.txt)") ;;
    *) echo "cloudbake compare could not run (exit $status)" >&2; exit 2 ;;
  esac
done

# A golden whose asset is gone is a failure too: delete the golden on purpose.
if [ "${CLOUDBAKE_UPDATE_GOLDENS:-0}" != 1 ]; then
  for folder in "$golden"/*/; do
    asset=$(basename "$folder")
    [ -d "$work/out/$asset" ] || [ -n "$(compgen -G "$assets/$asset.usd*")" ] \
      || failed+=("$asset: golden without an input in $assets")
  done
fi

if [ ${#failed[@]} -gt 0 ]; then
  printf 'FAIL: %s\n' "${failed[@]}"
  exit 1
fi
echo "PASS: ${#inputs[@]} assets match $golden"
