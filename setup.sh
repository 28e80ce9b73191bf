#!/usr/bin/env bash
# Installs what Spark-RS needs on a fresh Debian machine with a Rust toolchain.
set -euo pipefail
cd "$(dirname "$0")"
cargo build --release --workspace
