#!/usr/bin/env bash
# The installed library as a user meets it: install the build tree to a fresh prefix, build
# examples/shield_step against that prefix alone (find_package(beliefguard)), run it on tiger.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
test -f "$prefix/include/beliefguard/version.hpp" || { echo "no version.hpp installed"; exit 1; }
if [ -e "$prefix/include/beliefguard/transport" ]; then
  echo "transport headers installed: the core library must not carry DDS"; exit 1
fi

cmake -S "$src/examples/shield_step" -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
grep -q "beliefguard [0-9.]* from $prefix/" "$work/configure.log" ||
  { echo "find_package(beliefguard) did not find the installed prefix:"; cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" -j2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
if grep -q -- "-I$src\|-isystem $src\|$build" "$work/example/compile_commands.json"; then
  echo "the example was compiled against the source or build tree:"
  cat "$work/example/compile_commands.json"; exit 1
fi
if ldd "$work/example/shield_step" | grep -E "fastrtps|fastcdr|ddsc"; then
  echo "the example links a DDS library"; exit 1
fi

out=$("$work/example/shield_step" "$src/tests/data/cli/tiger.pomdp" \
  "$src/tests/data/cli/tiger-safety.yaml" hear-left)
echo "$out"
# Listen is decided at step 0 (its reward beats opening); listen + hear-left from uniform: 0.85/0.15.
for expected in "step 0: h 0.2, action listen" "P(tiger-left) = 0.85" "P(tiger-right) = 0.15"; do
  grep -qF "$expected" <<< "$out" || { echo "missing: $expected"; exit 1; }
done
