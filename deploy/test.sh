#!/usr/bin/env bash
# The test command: set-up (Debian packages, build) and the whole ctest suite.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/deploy/setup.sh"
cd "${EVOLVE_BUILD_DIR:-$here/build}"
ctest -j"$(nproc)" --output-on-failure --timeout 900
