#!/usr/bin/env bash
# Fails, naming the files, when a tracked C++ source is not formatted by the project's .clang-format.
# Fix with: git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check-format: clang-format not installed (scripts/install-deps.sh)"; exit 2; }
unformatted=()
while IFS= read -r f; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || unformatted+=("$f")
done < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [ ${#unformatted[@]} -ne 0 ]; then
  echo "check-format: ${#unformatted[@]} file(s) differ from .clang-format ($(clang-format --version)):"
  printf '  %s\n' "${unformatted[@]}"
  exit 1
fi
echo "check-format: $(git ls-files '*.cpp' '*.hpp' '*.h' | wc -l) files formatted"
