# Re-bake a studio's cloud assets and check them against the goldens committed beside them.
#
# Copy this file to .github/workflows/ and examples/ci/bake_and_compare.sh to ci/ in your repo.
# Expected layout: clouds/<asset>.usda (inputs), golden/<asset>/<cloud>/atlas.{png,exr,json}.
# Goldens are only comparable when baked by the same cloudbake version on the same renderer:
# pin both (the version below, and the runner image, whose Mesa llvmpipe does the rendering).
name: cloud bakes

on:
  pull_request:
  push:
    branches: [main]
  workflow_dispatch:
    inputs:
      update_goldens:
        description: "Re-bake and upload new goldens as an artifact instead of comparing"
        type: boolean
        default: false

jobs:
  bake-and-compare:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
        with:
          lfs: true  # if goldens live in Git LFS

      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"

      - name: Mesa's software OpenGL through EGL (no GPU on hosted runners)
        run: |
          sudo apt-get update
          sudo apt-get install -y --no-install-recommends libegl1 libegl-mesa0 libgl1-mesa-dri

      - name: Install cloudbake (pinned: a new version may change pixels)
        run: pip install "cloudbake==0.1.0"

      - name: Bake and compare against golden/
        if: ${{ !inputs.update_goldens }}
        env:
          # Small goldens (KiB): a few frames at a small tile; "" bakes at the full defaults.
          CLOUDBAKE_BAKE_OPTIONS: "--frames 4 --tile 64"
          # The policy's defaults (fail 0.004, failpercent 0.02 %, hardfail 0.012); loosen here.
          CLOUDBAKE_COMPARE_OPTIONS: ""
        run: bash ci/bake_and_compare.sh clouds golden cloudbake-ci

      - name: Keep the difference images, the tables and the new bakes
        if: ${{ failure() && !inputs.update_goldens }}
        uses: actions/upload-artifact@v4
        with:
          name: cloudbake-diffs
          path: |
            cloudbake-ci/diffs
            cloudbake-ci/compare
            cloudbake-ci/out
          retention-days: 14
          if-no-files-found: warn

      - name: Re-bake into golden/ (explicit update switch)
        if: ${{ inputs.update_goldens }}
        env:
          CLOUDBAKE_UPDATE_GOLDENS: "1"
          CLOUDBAKE_BAKE_OPTIONS: "--frames 4 --tile 64"  # the same options as the check
        run: bash ci/bake_and_compare.sh clouds golden cloudbake-ci

      - name: Offer the new goldens for review (commit them yourself)
        if: ${{ inputs.update_goldens }}
        uses: actions/upload-artifact@v4
        with:
          name: cloudbake-new-goldens
          path: golden
          retention-days: 14
