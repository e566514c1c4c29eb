#!/usr/bin/env bash
# Worlds are plugins: no file outside a world's folder includes that world's headers. Allowed:
#   src/vla/sim/worlds/<w>/*   the world itself
#   src/vla/sim/registry.cpp   the one line per world
#   tests/sim/<w>_*            the world's own unit tests
#   bench/<w>_*                the world's own micro-benchmarks
#   the allow-list below       files still to migrate; it must shrink, never grow
# Fails naming each file that breaks the rule, and each allow-listed file that no longer
# includes a world header (take it off the list).
#   tests/lint/world_includes.sh [REPO_ROOT]
set -euo pipefail
cd "${1:-$(dirname "$0")/../..}"

# Still to migrate onto sim::World (issue 23, phase 2).
allow=(
)
# The list's size today; lower it as files are migrated, never raise it.
max_allowed=0
if ((${#allow[@]} > max_allowed)); then
  echo "world_includes: the allow-list grew to ${#allow[@]} (at most $max_allowed): migrate instead"
  exit 1
fi

if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -co --exclude-standard -- 'src/*.h' 'src/*.cpp' 'apps/*.h' \
    'apps/*.cpp' 'tests/*.h' 'tests/*.cpp' 'bench/*.cpp' 'bench/*.h')
else
  mapfile -t files < <(find src apps tests bench -name '*.h' -o -name '*.cpp' | sort)
fi

bad=()
declare -A includes_world=()
for f in "${files[@]}"; do
  [[ -f $f ]] || continue
  mapfile -t worlds < <(grep -oE '^\s*#\s*include\s+"vla/sim/worlds/[A-Za-z0-9_]+/' "$f" |
    sed -E 's|.*worlds/([A-Za-z0-9_]+)/|\1|' | sort -u)
  ((${#worlds[@]})) || continue
  includes_world[$f]=1
  [[ $f == src/vla/sim/registry.cpp ]] && continue
  [[ " ${allow[*]} " == *" $f "* ]] && continue
  for w in "${worlds[@]}"; do
    case $f in
      src/vla/sim/worlds/"$w"/*) ;;
      tests/sim/"$w"_*) ;;
      bench/"$w"_*) ;;
      *) bad+=("$f includes the $w world's headers") ;;
    esac
  done
done
for f in "${allow[@]}"; do
  if [[ -z ${includes_world[$f]:-} ]]; then
    bad+=("$f is allow-listed but includes no world header: take it off the list")
  fi
done
if ((${#bad[@]})); then
  echo "world_includes: only a world's own folder (and sim/registry.cpp) may include its headers;"
  echo "take the world through sim::World (sim/world.h, sim/registry.h) instead:"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "world_includes: ${#files[@]} files, ${#allow[@]} still allow-listed"
