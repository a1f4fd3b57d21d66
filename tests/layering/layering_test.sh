#!/usr/bin/env bash
# Checks, for every module target, which modules' headers its include path reaches (with
# __has_include, so the probe costs milliseconds): exactly the module itself and its declared
# dependencies, and no module added after it (the order of docs/architecture.md, "Modules").
# Then compiles one real upward include (sim including reasoner) and expects the compiler's
# "No such file" error, and checks
# that no source under src/ reaches around the include path with "../".
set -euo pipefail
cxx="$1" table="$2" src_root="$3" order="$4" work="$5"
rm -rf "$work"
mkdir -p "$work"
read -r -a modules <<<"$order"
failures=0

for line_module in "${modules[@]}"; do
  line=$(grep "^${line_module}|" "$table")
  IFS='|' read -r module expected dirs <<<"$line"
  flags=()
  for dir in $dirs; do flags+=(-I "$dir"); done
  probe="$work/probe_${module}.cpp"
  : >"$probe"
  for other in "${modules[@]}"; do
    header=$(cd "$src_root/src/$other" && ls -- *.hpp | head -n 1)
    printf '#if __has_include("%s/%s")\nseen %s\n#endif\n' "$other" "$header" "$other" >>"$probe"
  done
  seen=$("$cxx" -std=c++20 -E -P "${flags[@]}" "$probe" | sed -n 's/^seen //p' | sort | tr '\n' ' ')
  want=$(tr ' ' '\n' <<<"$expected" | sed '/^$/d' | sort | tr '\n' ' ')
  if [[ "$seen" != "$want" ]]; then
    echo "FAIL: module $module sees {$seen}, declared {$want}"
    failures=$((failures + 1))
  fi
  # No module may see one that comes after it in the dependency order.
  after=0
  for other in "${modules[@]}"; do
    if [[ $after == 1 && " $seen " == *" $other "* ]]; then
      echo "FAIL: module $module sees $other, which is higher in the module order"
      failures=$((failures + 1))
    fi
    [[ "$other" == "$module" ]] && after=1
  done
  echo "ok: $module sees {$seen}"
done

# A real upward include must fail to compile with the compiler's own error.
sim_line=$(grep '^sim|' "$table")
IFS='|' read -r _ _ sim_dirs <<<"$sim_line"
sim_flags=()
for dir in $sim_dirs; do sim_flags+=(-I "$dir"); done
printf '#include "core/errors.hpp"\n#include "reasoner/reasoner.hpp"\n' >"$work/upward.cpp"
if "$cxx" -std=c++20 -fsyntax-only "${sim_flags[@]}" "$work/upward.cpp" 2>"$work/upward.err"; then
  echo "FAIL: src/sim could include reasoner/reasoner.hpp"
  failures=$((failures + 1))
elif ! grep -q 'reasoner/reasoner.hpp: No such file or directory' "$work/upward.err"; then
  echo "FAIL: the upward include failed for another reason:"
  cat "$work/upward.err"
  failures=$((failures + 1))
else
  echo "ok: sim including reasoner/reasoner.hpp fails: $(grep -m1 'No such file' "$work/upward.err")"
fi

if grep -rnE '#include[[:space:]]*"\.\./' "$src_root/src"; then
  echo "FAIL: an include above reaches around the module include path with ../"
  failures=$((failures + 1))
fi
exit $((failures > 0))
