#!/usr/bin/env bash
# The test of .ci/doc-test itself, on a scratch document: a good block passes, an
# illustration is not run, and a broken command fails the run naming its block's and its
# own file:line, with its output. Usage: doc_test_runner_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1
build_dir=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() {
  echo "doc_test_runner_test: $*" >&2
  [[ -f $scratch/out ]] && sed 's/^/  | /' "$scratch/out" >&2
  exit 1
}

cat >"$scratch/good.md" <<'EOF'
# A document

```sh
echo made >made.txt
test -L CMakeLists.txt && test -L build && test -d engine
[[ $DOC_TEST == 1 ]]
```

<!-- doc-test: illustration -->
```sh
exit 7
```

```text
exit 8
```

```sh
grep -q made made.txt
```
EOF
"$source_dir/.ci/doc-test" "$build_dir" "$scratch/good.md" >"$scratch/out" 2>&1 ||
  fail "a good document failed"
grep -qx "doc-test: $scratch/good.md:3" "$scratch/out" || fail "the first block was not named"
grep -qx "doc-test: $scratch/good.md:18" "$scratch/out" || fail "the last block was not named"
grep -q "2 blocks run, 1 illustrations skipped, 0 file(s) failed" "$scratch/out" ||
  fail "the summary is wrong"

cat >"$scratch/broken.md" <<'EOF'
# A broken document

```sh
echo first block
```

Text between the blocks.

```sh
echo the output before it
ls does-not-exist-here
echo not reached
```
EOF
status=0
"$source_dir/.ci/doc-test" "$build_dir" "$scratch/good.md" "$scratch/broken.md" \
  "$scratch/missing.md" >"$scratch/out" 2>&1 || status=$?
[[ $status -eq 1 ]] || fail "a broken document gave exit status $status, not 1"
grep -qx "doc-test: FAILED: the block at $scratch/broken.md:9 (exit status 2)" "$scratch/out" ||
  fail "the failing block's file:line is not named"
grep -qx "doc-test: the command at $scratch/broken.md:11: ls does-not-exist-here" "$scratch/out" ||
  fail "the failing command's file:line is not named"
grep -qx "  the output before it" "$scratch/out" || fail "the block's output is not shown"
grep -q "does-not-exist-here.*No such file" "$scratch/out" || fail "the error is not shown"
if grep -q "not reached\|first block" "$scratch/out"; then fail "output of other commands shown"; fi
grep -qx "doc-test: $scratch/missing.md: not found, skipped" "$scratch/out" ||
  fail "a missing document is not noted"
grep -q "1 file(s) failed: $scratch/broken.md$" "$scratch/out" || fail "the summary is wrong"
# A build command in an unmarked block fails its file before anything runs (it would
# reconfigure BUILD_DIR); marked, it is skipped.
printf '%s\n' '```sh' 'touch ran-before-the-check' '```' '' '```sh' 'cmake -S . -B build' '```' \
  >"$scratch/unmarked.md"
status=0
"$source_dir/.ci/doc-test" "$build_dir" "$scratch/unmarked.md" >"$scratch/out" 2>&1 || status=$?
[[ $status -eq 1 ]] || fail "an unmarked cmake block gave exit status $status, not 1"
grep -q "^doc-test: $scratch/unmarked.md:6: \`cmake\` .*mark its block" "$scratch/out" ||
  fail "the unmarked block is not named"
if grep -q "^doc-test: $scratch/unmarked.md:1$" "$scratch/out"; then fail "a block ran"; fi
sed -i '5i <!-- doc-test: illustration -->' "$scratch/unmarked.md"
"$source_dir/.ci/doc-test" "$build_dir" "$scratch/unmarked.md" >"$scratch/out" 2>&1 ||
  fail "a marked cmake block failed"
echo "doc_test_runner_test: passed"
