#!/usr/bin/env bash
# Installs PyTorch 2.13.0 from PyPI once per machine, in a cache outside the checkout, and prints the
# environment that builds and runs tch 0.26 against it. Source-able:
#   eval "$(scripts/torch-env.sh)"
# The cache lives in $SPARK_RS_CACHE (default ~/.cache/spark-rs), so every clone, CI's included,
# reuses the same installation.
set -euo pipefail

TORCH_VERSION=2.13.0
CACHE="${SPARK_RS_CACHE:-$HOME/.cache/spark-rs}"
VENV="$CACHE/torch-$TORCH_VERSION"

find_python() {
    # The wheel exists for CPython 3.11 on x86-64 Linux.
    for candidate in python3.11 python3; do
        if command -v "$candidate" >/dev/null 2>&1 &&
            "$candidate" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)'; then
            command -v "$candidate"
            return 0
        fi
    done
    return 1
}

if [ ! -f "$VENV/.installed" ]; then
    PYTHON="$(find_python)" || {
        echo "torch-env: CPython 3.11 is needed for the PyTorch $TORCH_VERSION wheel" >&2
        echo "torch-env: on Debian: apt-get install python3.11 python3.11-venv" >&2
        exit 1
    }
    echo "torch-env: installing PyTorch $TORCH_VERSION into $VENV (once per machine, ~5 GB)" >&2
    rm -rf "$VENV"
    mkdir -p "$CACHE"
    "$PYTHON" -m venv "$VENV" >&2
    "$VENV/bin/pip" install --quiet --disable-pip-version-check "torch==$TORCH_VERSION" >&2
    touch "$VENV/.installed"
fi

echo "export PATH=\"$VENV/bin:\$PATH\""
echo "export LIBTORCH_USE_PYTORCH=1"
