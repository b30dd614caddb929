#!/usr/bin/env bash
# clang-tidy with the project's .clang-tidy over the project's own sources (common/, services/,
# agents/; not the tests, which gtest macros make noisy), warnings as errors.
#   scripts/tidy.sh [--since REV] [BUILD_DIR]
# --since REV checks only the sources changed since REV; BUILD_DIR holds compile_commands.json
# (default build/release).
set -euo pipefail
cd "$(dirname "$0")/.."
since=""
if [ "${1:-}" = "--since" ]; then since="$2"; shift 2; fi
build="${1:-build/release}"
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy not installed (scripts/install-deps.sh)"; exit 2; }
[ -f "$build/compile_commands.json" ] || { echo "tidy: no $build/compile_commands.json (build first)"; exit 2; }
pattern=(':(glob)common/**/*.cpp' ':(glob)services/**/*.cpp' ':(glob)agents/**/*.cpp')
if [ -n "$since" ] && git cat-file -e "$since^{commit}" 2>/dev/null; then
  mapfile -t files < <(git diff --name-only --diff-filter=d "$since" HEAD -- "${pattern[@]}")
  scope="changed since $(git rev-parse --short "$since")"
else
  [ -n "$since" ] && echo "tidy: $since is not in this clone; checking every source"
  mapfile -t files < <(git ls-files -- "${pattern[@]}")
  scope="all"
fi
if [ ${#files[@]} -eq 0 ]; then
  echo "tidy: no sources ${scope}"
  exit 0
fi
echo "tidy: ${#files[@]} sources (${scope})"
# clang-tidy counts on stderr the warnings it suppressed in system headers ("N warnings generated."):
# only the findings are shown.
printf '%s\n' "${files[@]}" | xargs -P "$(nproc)" -n 1 bash -c \
  'out=$(clang-tidy -p "$0" --quiet "$1" 2>&1); rc=$?; grep -v -e "warnings generated\.$" -e "^$" <<<"$out" || true; exit $rc' "$build"
echo "tidy: clean"
