#!/usr/bin/env bash
# Regenerates tests/render/golden/*.png from the current renderer (headless, OSMesa), after a
# deliberate change to shaders or framing. Look at the new PNGs before committing them.
#   tests/render/update_golden.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}
cmake --build "$build" --target test_render
HEADMOTION_UPDATE_GOLDEN=1 "$build/test_render" --gtest_filter='RenderGolden.*'
ls -l "$here/tests/render/golden"
