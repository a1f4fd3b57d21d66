#!/usr/bin/env bash
# Installs the fras build into a scratch prefix, builds the consumer project against it with
# find_package(fras), and runs it; then runs the installed CLI from a folder outside any source
# tree, after moving the prefix, as a user of the installed fras does.
set -euo pipefail
build_dir="$1" consumer_src="$2" work="$3" source_dir="$4"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$consumer_src" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
LD_LIBRARY_PATH="$work/prefix/lib:${LD_LIBRARY_PATH:-}" "$work/build/fras_consumer" "$work/prefix"
test -x "$work/prefix/bin/fras"
"$work/prefix/bin/fras" --version

# The installed data travel with the prefix: share/fras/{asp,configs,web} next to lib/libfras.
mv "$work/prefix" "$work/moved"
fras="$work/moved/bin/fras"
for file in configs/paper.yaml configs/robust.yaml asp/domain.lp web/index.html; do
  test -f "$work/moved/share/fras/$file" || { echo "not installed: share/fras/$file" >&2; exit 1; }
done
# The installed profile is the one read: a mark added to the installed copy shows in the dump.
echo "seed: 4242" >>"$work/moved/share/fras/configs/paper.yaml"
mkdir -p "$work/elsewhere"
cd "$work/elsewhere"
"$fras" config --config paper --dump | grep -qx "seed: 4242" ||
  { echo "fras config --config paper did not read the installed profile" >&2; exit 1; }
# No --config: the built-in defaults, no file needed.
"$fras" config --dump | grep -qx "seed: 1" || { echo "fras config --dump: not the built-in defaults" >&2; exit 1; }
# The installed knowledge base plans an exported context (FRAS_ASP_DIR unset).
env -u FRAS_ASP_DIR "$fras" plan --context "$source_dir/asp/tests/scenario_a.lp" | grep -q "^grasp(" ||
  { echo "fras plan from the installed prefix found no grasp" >&2; exit 1; }
echo "installed CLI ok from $work/elsewhere"
