#!/usr/bin/env bash
# Formats every C++ file of the tree with clang-format 14 (Debian's clang-format-14) and the style of
# .clang-format; the same version everywhere, so the check below means the same on every machine.
#
#   scripts/format.sh            rewrite the files that differ
#   scripts/format.sh --check    rewrite nothing; list the files that differ, exit 1 if there are any (.ci/run)
#
# The files: *.cpp, *.hpp, *.h, *.cc known to git (so no build folders, node_modules or web/vendor), except the
# fuzz corpora and regression inputs. Environment: TAVA_CLANG_FORMAT, the clang-format to use.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
check=0
case "${1:-}" in
  "") ;;
  --check) check=1 ;;
  *) echo "usage: scripts/format.sh [--check]" >&2; exit 2 ;;
esac

clang_format="${TAVA_CLANG_FORMAT:-}"
if [ -z "$clang_format" ]; then
  if command -v clang-format-14 >/dev/null 2>&1; then
    clang_format=clang-format-14
  elif command -v clang-format >/dev/null 2>&1 && clang-format --version | grep -q "version 14\."; then
    clang_format=clang-format
  else
    echo "format: clang-format 14 not found (scripts/install-deps.sh test installs clang-format-14)" >&2
    exit 1
  fi
fi

cd "$root"
mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h' '*.cc' |
                     grep -v -E '^(web/vendor|fuzz/corpus|fuzz/regressions|build[^/]*)/' || true)
if [ ${#files[@]} -eq 0 ]; then
  echo "format: no C++ files found under $root" >&2
  exit 1
fi

if [ "$check" -eq 0 ]; then
  printf '%s\0' "${files[@]}" | xargs -0 "$clang_format" -i --style=file
  echo "format: ${#files[@]} files formatted with $("$clang_format" --version | sed 's/.*version //')"
  exit 0
fi

differ=()
for f in "${files[@]}"; do
  if ! "$clang_format" --style=file "$f" | cmp -s - "$f"; then
    differ+=("$f")
  fi
done
if [ ${#differ[@]} -ne 0 ]; then
  echo "format: ${#differ[@]} of ${#files[@]} files differ from .clang-format (scripts/format.sh rewrites them):" >&2
  printf '  %s\n' "${differ[@]}" >&2
  exit 1
fi
echo "format: all ${#files[@]} files formatted"
