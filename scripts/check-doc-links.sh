#!/usr/bin/env bash
# Checks the relative links of the project's documentation: every [text](target) in README.md and
# docs/*.md (outside code blocks and code spans) whose target is not a URL must name a file or
# folder that exists, relative to the page; a "#anchor" (alone or after a .md target) must be a
# heading of that page, spelled as GitHub makes heading anchors (lower case, punctuation
# dropped, spaces to hyphens, "-1", "-2" ... for repeats).
#
#   scripts/check-doc-links.sh [ROOT]     checks ROOT (default: the repository) and prints each
#                                         broken link as "file:line: target: reason"; exit 1 if any
#   scripts/check-doc-links.sh --self-test
#                                         checks the fixtures in tests/data/doc_links: `good` must
#                                         pass, `broken` must fail with exactly its known broken links
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)

# The pages of a root: README.md and docs/*.md (those present).
pages() {
  local root=$1
  [ -f "$root/README.md" ] && echo "$root/README.md"
  if [ -d "$root/docs" ]; then
    find "$root/docs" -maxdepth 1 -name '*.md' -type f | LC_ALL=C sort
  fi
}

# awk program shared by both passes. Mode "links": prints "line<TAB>target" for each link of the
# page. Mode "anchors": prints each heading's anchor.
read -r -d '' AWK_PROG <<'EOF' || true
function slug(h,   s) {
  s = tolower(h)
  gsub(/`/, "", s)
  gsub(/[!"#$%&'()*+,.\/:;<=>?@\[\\\]^{|}~]/, "", s)
  gsub(/ /, "-", s)
  return s
}
BEGIN { fence = 0 }
{
  line = $0
  if (line ~ /^[ \t]*(```|~~~)/) { fence = !fence; next }
  if (fence) next
  if (mode == "anchors") {
    if (line ~ /^#+[ \t]/) {
      h = line
      sub(/^#+[ \t]+/, "", h)
      sub(/[ \t]+#*[ \t]*$/, "", h)
      s = slug(h)
      if (s in seen) { seen[s]++; print s "-" seen[s] - 1 } else { seen[s] = 1; print s }
    }
    next
  }
  # links: drop code spans first (a `[a](b)` inside backticks is not a link)
  gsub(/`[^`]*`/, "", line)
  while (match(line, /\]\([^) \t]+( +"[^"]*")?\)/)) {
    t = substr(line, RSTART + 2, RLENGTH - 3)
    sub(/ +"[^"]*"$/, "", t)
    print NR "\t" t
    line = substr(line, RSTART + RLENGTH)
  }
}
EOF

# Checks one root; prints the broken links; returns 1 when there are any, 2 when it cannot check.
check_root() {
  local root=$1 broken=0 page line target path anchor dir file links anchors list
  [ -f "$root/README.md" ] || { echo "check-doc-links: $root/README.md missing" >&2; return 2; }
  list=$(pages "$root") || return 2
  while IFS= read -r page; do
    dir=$(dirname "$page")
    links=$(awk -v mode=links "$AWK_PROG" "$page") || { echo "check-doc-links: awk failed on $page" >&2; return 2; }
    while IFS=$'\t' read -r line target; do
      [ -n "$target" ] || continue
      case "$target" in
        http://* | https://* | mailto:*) continue ;;
      esac
      path=${target%%#*}
      anchor=""
      [[ "$target" == *"#"* ]] && anchor=${target#*#}
      if [ -z "$path" ]; then
        file=$page
      else
        file=$dir/$path
        if [ ! -e "$file" ]; then
          echo "${page#"$root"/}:$line: $target: no such file or folder"
          broken=$((broken + 1))
          continue
        fi
      fi
      if [ -n "$anchor" ]; then
        if [[ "$file" != *.md ]] || [ -d "$file" ]; then
          echo "${page#"$root"/}:$line: $target: an anchor on a page that is not markdown"
          broken=$((broken + 1))
        else
          anchors=$(awk -v mode=anchors "$AWK_PROG" "$file") || { echo "check-doc-links: awk failed on $file" >&2; return 2; }
          grep -qxF -- "$anchor" <<< "$anchors" && continue
          echo "${page#"$root"/}:$line: $target: no heading with anchor #$anchor in ${file#"$root"/}"
          broken=$((broken + 1))
        fi
      fi
    done <<< "$links"
  done <<< "$list"
  [ "$broken" -eq 0 ] || return 1
}

if [ "${1:-}" = "--self-test" ]; then
  fixtures=$here/tests/data/doc_links
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  rc=0
  check_root "$fixtures/good" > "$tmp/good" || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "self-test: the good fixture does not pass (exit $rc):"; cat "$tmp/good"; exit 1
  fi
  rc=0
  check_root "$fixtures/broken" > "$tmp/broken" || rc=$?
  if [ "$rc" -ne 1 ]; then
    echo "self-test: the broken fixture gave exit $rc, not 1:"; cat "$tmp/broken"; exit 1
  fi
  if ! diff -u "$fixtures/broken/expected.txt" "$tmp/broken"; then
    echo "self-test: the broken fixture's report differs from expected.txt"; exit 1
  fi
  echo "self-test: the good fixture passes; the broken one fails with its $(wc -l < "$fixtures/broken/expected.txt") broken links"
  exit 0
fi

root=$(cd "${1:-$here}" && pwd)
rc=0
check_root "$root" || rc=$?
if [ "$rc" -eq 0 ]; then
  echo "check-doc-links: every relative link in README.md and docs/*.md resolves"
else
  [ "$rc" -eq 1 ] && echo "check-doc-links: broken links above" >&2
  exit "$rc"
fi
