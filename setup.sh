#!/usr/bin/env bash
# Sets up Spark-RS on a fresh Debian machine with a Rust toolchain and CPython 3.11:
# PyTorch 2.13.0 for the agent (once per machine, in ~/.cache/spark-rs), then a release
# build of the whole workspace (servers and agent).
set -euo pipefail
cd "$(dirname "$0")"
eval "$(scripts/torch-env.sh)"
cargo build --release --workspace
