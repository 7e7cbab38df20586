#!/usr/bin/env bash
# The test of .ci/doc-tables on scratch copies of the documents: empty tables are stale and
# the check names the file and table; --write fills them and the check then passes; an
# edited table is stale again; a missing marker or document is an error.
# Usage: doc_tables_script_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1
build_dir=$2
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
fail() {
  echo "doc_tables_script_test: $*" >&2
  [[ -f $root/out ]] && sed 's/^/  | /' "$root/out" >&2
  exit 1
}
tables() { "$source_dir/.ci/doc-tables" "$@" "$build_dir" >"$root/out" 2>&1; }

mkdir -p "$root/engine/app" "$root/bench" "$root/scenes"
document() { # FILE NAME...: a document with an empty table for each NAME
  local file=$1
  shift
  printf '# %s\n\nText above.\n' "$file" >"$root/$file"
  for name in "$@"; do
    printf '\n<!-- generated: %s -->\n<!-- end: %s -->\n\nText below.\n' "$name" "$name" \
      >>"$root/$file"
  done
}
document engine/app/README.md frame-options batch-keys
document bench/README.md bench-sweeps
document scenes/README.md scene-render-fields

if tables --root "$root"; then fail "empty tables passed the check"; fi
for stale in "engine/app/README.md: the table frame-options" "engine/app/README.md: the table \
batch-keys" "bench/README.md: the table bench-sweeps" "scenes/README.md: the table \
scene-render-fields"; do
  grep -q "^doc-tables: $stale is stale" "$root/out" || fail "not named: $stale"
done
tables --write --root "$root" || fail "--write failed"
tables --root "$root" || fail "written tables failed the check"
grep -q '^| `--slices N` |' "$root/engine/app/README.md" || fail "no --slices row"
grep -q '^| `scene.extras.shafts.render` | `width` |' "$root/scenes/README.md" ||
  fail "no render.width row"
grep -q '^Text below.$' "$root/scenes/README.md" || fail "the text around a table was lost"

# A row missing (a setting the docs leave out) or one added (a setting that does not exist).
sed -i '/^| `--width W` |/d' "$root/engine/app/README.md"
if tables --root "$root"; then fail "a missing row passed"; fi
grep -q "^doc-tables: engine/app/README.md: the table frame-options is stale" "$root/out" ||
  fail "a missing row is not named"
tables --write --root "$root" || fail "--write failed"
sed -i 's/^| `width` |/| `width` |\n| `no_such_key` | a number | `--none` | |/' \
  "$root/engine/app/README.md"
if tables --root "$root"; then fail "an added row passed"; fi
grep -q "^doc-tables: engine/app/README.md: the table batch-keys is stale" "$root/out" ||
  fail "an added row is not named"

sed -i '/^<!-- end: bench-sweeps -->$/d' "$root/bench/README.md"
if tables --write --root "$root"; then fail "a missing end marker passed"; fi
grep -q "bench/README.md: no line \`<!-- end: bench-sweeps -->\`" "$root/out" ||
  fail "a missing end marker is not named"
rm "$root/scenes/README.md"
if tables --root "$root"; then fail "a missing document passed"; fi
grep -q "scenes/README.md: missing" "$root/out" || fail "a missing document is not named"
echo "doc_tables_script_test: passed"
