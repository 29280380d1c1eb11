#!/usr/bin/env bash
# check_docs.sh cli ROOT BINARY | links ROOT | readme ROOT
set -euo pipefail
what=$1 root=$2
case $what in
  cli)
    if ! diff <(bash "$root/scripts/cli-docs" "$3") "$root/docs/cli.md"; then
      echo "docs/cli.md is out of date: run scripts/cli-docs build/apps/coplanar > docs/cli.md" >&2
      exit 1
    fi ;;
  links)
    bad=0
    for f in "$root"/README.md "$root"/CHANGELOG.md "$root"/docs/*.md; do
      dir=$(dirname "$f")
      # [text](target) with a relative target (no scheme, no pure anchor).
      while IFS= read -r target; do
        target=${target%%#*}
        [ -z "$target" ] && continue
        if [ ! -e "$dir/$target" ]; then
          echo "$f: link to missing $target" >&2
          bad=1
        fi
      done < <(grep -o '](\([^)#:]*\)\(#[^)]*\)\?)' "$f" | sed 's/^](//; s/)$//')
    done
    exit $bad ;;
  readme)
    n=$(wc -l <"$root/README.md")
    if [ "$n" -gt 200 ]; then
      echo "README.md has $n lines (at most 200: the long chapters belong in docs/)" >&2
      exit 1
    fi ;;
  *) echo "check_docs.sh: unknown check $what" >&2; exit 2 ;;
esac
