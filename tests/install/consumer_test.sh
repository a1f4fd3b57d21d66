#!/usr/bin/env bash
# Installs the fras build into a scratch prefix, builds the consumer project against it with
# find_package(fras), and runs it.
set -euo pipefail
build_dir="$1" consumer_src="$2" work="$3"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$consumer_src" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
LD_LIBRARY_PATH="$work/prefix/lib:${LD_LIBRARY_PATH:-}" "$work/build/fras_consumer" "$work/prefix"
test -x "$work/prefix/bin/fras"
"$work/prefix/bin/fras" --version
