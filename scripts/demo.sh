#!/usr/bin/env bash
# Set up, build, and run `splinecast demo` on the built-in scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/cli/splinecast demo --out-dir splinecast-demo "$@"
echo "(the command is ./build/cli/splinecast; run it with --help for every subcommand)"
