#!/usr/bin/env bash
# The test command of the README: sets the machine up, checks the dependency graph, runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"

# Exactly one version of the crates whose types must interoperate.
dups=$(cargo tree -d -e normal --depth 0 --prefix none 2>/dev/null | grep -E '^(glam|parry3d|nalgebra|wgpu|rapier3d) v' | sort -u || true)
if [ -n "$dups" ]; then
    echo "error: two versions of a core crate are linked (they do not interoperate):" >&2
    echo "$dups" >&2
    exit 1
fi
echo "dependency check: one version each of glam, parry3d, nalgebra, wgpu, rapier3d"

# Incremental caches are of no use to a one-shot run and cost disk; a CI machine once ran out.
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"
df -h . | awk 'NR==2 {print "disk before the build: " $4 " free of " $2}'
cargo test --all-targets "$@"
cargo test --doc
# Issue 13: the same seed must give the same episode with every build of a commit. The golden
# logs were blessed under the test profile; the release build (the one that renders videos)
# must replay them, planner re-run included, bit for bit.
cargo test --release --test replay --test deterministic_math
df -h . | awk 'NR==2 {print "disk after the tests: " $4 " free of " $2}'
du -sh target 2>/dev/null | awk '{print "target/ holds " $1}'
