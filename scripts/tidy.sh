#!/usr/bin/env bash
# clang-tidy (Debian's clang-tidy-14) over the library's sources, src/**/*.cpp, with the checks
# of .clang-tidy (their headers are checked with them: HeaderFilterRegex), on the compile commands
# of a configured build (default build/release). Any finding fails: .clang-tidy sets
# WarningsAsErrors. Usage: scripts/tidy.sh [build-dir]; FRAS_JOBS sets the parallel runs,
# FRAS_TIDY_CHECKS replaces the checks (e.g. 'clang-analyzer-*', which .clang-tidy leaves out).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build="${1:-build/release}"
jobs="${FRAS_JOBS:-$(nproc)}"
if [[ ! -f "$build/compile_commands.json" ]]; then
  echo "tidy: $build/compile_commands.json not found: configure first (cmake --preset release)" >&2
  exit 2
fi
start=$(date +%s)
# The translation units are those of the build's compile commands: the library's src/**/*.cpp, or,
# in a unity build (the release preset), the unity files that include them, whose included sources
# HeaderFilterRegex reports on like headers. clang 14 cannot compile the sparse Cholesky
# factorisation (target_clones on templates; see .clang-tidy), which unity builds keep on its own.
build_abs="$(cd "$build" && pwd)"
mapfile -t files < <(jq -r '.[].file' "$build/compile_commands.json" |
  grep -E "^($root/src/.*\.cpp|$build_abs/src/.*/Unity/unity_[0-9]+_cxx\.cxx)\$" |
  grep -v -E '^'"$root"'/src/sim/(linalg/)?(sparse_cholesky|approximate_solve)\.cpp$' | sort -u)
if ((${#files[@]} == 0)); then
  echo "tidy: no library sources in $build/compile_commands.json" >&2
  exit 2
fi
checks=()
if [[ -n "${FRAS_TIDY_CHECKS:-}" ]]; then checks=("--checks=-*,${FRAS_TIDY_CHECKS}"); fi
# A unity file includes .cpp files by design, which bugprone-suspicious-include would report.
if printf '%s\n' "${files[@]}" | grep -q '/Unity/unity_'; then
  checks=("--checks=${FRAS_TIDY_CHECKS:+-*,${FRAS_TIDY_CHECKS},}-bugprone-suspicious-include")
fi
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 1 clang-tidy-14 -p "$build" --quiet "${checks[@]}" >"$log" 2>&1 || status=$?
if ((status != 0)); then
  grep -E 'warning:|error:' "$log" | sort -u >&2 || cat "$log" >&2
  echo "tidy: findings above (${#files[@]} files)" >&2
  exit 1
fi
echo "tidy: ${#files[@]} files clean in $(( $(date +%s) - start )) s"
