#!/usr/bin/env bash
# The main command of the README: sets the machine up and renders the default study's videos.
# Extra arguments go to `virtuesim render` (e.g. --jobs 2, --resolution 640x360).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"
cargo run --release --quiet -- render "$@"
