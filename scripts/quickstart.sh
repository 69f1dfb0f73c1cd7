#!/usr/bin/env bash
# The README's first command: install the dependencies, build (Release), run the default demo.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-dependencies.sh
cmake --preset release
cmake --build --preset release
# The default demo (examples/default.toml): the paper's protocol for 1500 frictional spheres,
# from a dilute gas to shear arrest, then its figures (docs/run.md).
./build/app/flowarrest run examples/default.toml --out runs/default --force
./build/app/flowarrest plot runs/default
