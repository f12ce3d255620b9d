#!/usr/bin/env bash
# Installs what virtuesim needs on a fresh Debian/Ubuntu machine: the system packages
# (ffmpeg, espeak-ng, the software Vulkan driver, fonts, Chromium and chromedriver for the
# study page's browser test, Slurm and munge for the single-node cluster of the sweep's
# Slurm test) and, if missing, a Rust toolchain.
# Safe to run again: it only installs what is not there yet.
set -euo pipefail

packages=(ffmpeg espeak-ng mesa-vulkan-drivers libvulkan1 libegl1 libegl-mesa0 fonts-dejavu-core chromium chromium-driver slurm-wlm munge ca-certificates curl pkg-config gcc)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "setup: installing ${missing[*]}" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

if ! command -v cargo >/dev/null 2>&1; then
    if [ -x "$HOME/.cargo/bin/cargo" ]; then
        export PATH="$HOME/.cargo/bin:$PATH"
    else
        echo "setup: installing the Rust toolchain with rustup" >&2
        curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal >&2
        export PATH="$HOME/.cargo/bin:$PATH"
    fi
fi
for tool in ffmpeg ffprobe espeak-ng cargo; do
    command -v "$tool" >/dev/null 2>&1 || { echo "setup: $tool is still missing after installation" >&2; exit 1; }
done
# Only the browser test (tests/study_browser.rs) needs these: a warning, not a failure.
for tool in chromium chromedriver; do
    command -v "$tool" >/dev/null 2>&1 || echo "setup: warning: $tool is missing; the study page's browser test will fail" >&2
done
# Only the sweep's Slurm test (tests/slurm_sweep.rs) needs these.
for tool in munged slurmctld slurmd sbatch; do
    command -v "$tool" >/dev/null 2>&1 || echo "setup: warning: $tool is missing; the Slurm sweep test will fail" >&2
done
