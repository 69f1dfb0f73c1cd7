#!/usr/bin/env bash
# The README's first command: install the dependencies, build (Release), run the default job.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-dependencies.sh
cmake --preset release
cmake --build --preset release
./build/app/flowarrest demo
