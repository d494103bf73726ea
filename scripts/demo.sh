#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a movie of the built-in default scene:
# installs what is missing, builds myxo (Release) and renders scenarios/demo.toml to demo.mp4.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target myxo
./build/cli/myxo movie demo --out demo.mp4
