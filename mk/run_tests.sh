#!/bin/sh
# Runs every test binary given, keeps going after a failure, and ends with one summary line
# ("N passed, N failed") counted over all test cases. Exit status is non-zero if any failed.
passed=0; failed=0; skipped=0; bad=""
for t in "$@"; do
  echo "== $t"
  out=$("$t" --gtest_brief=1 2>&1); rc=$?
  printf '%s\n' "$out" | grep -v '^\[==========\]\|^\[----------\]' | tail -n 40
  p=$(printf '%s\n' "$out" | sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' | tail -n1)
  # --gtest_brief prints a failed test once, where it fails ("[  FAILED  ] Suite.Name (12 ms)"),
  # and no list at the end: name them here, or the tail above can hide which one failed.
  names=$(printf '%s\n' "$out" | grep '^\[  FAILED  \] [^ ]* ([0-9]* ms)$')
  [ -n "$names" ] && printf 'failed in %s:\n%s\n' "$t" "$names"
  f=$(printf '%s\n' "$names" | grep -c 'FAILED'); [ "$f" = 0 ] && f=""
  s=$(printf '%s\n' "$out" | sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' | tail -n1)
  passed=$((passed + ${p:-0})); failed=$((failed + ${f:-0})); skipped=$((skipped + ${s:-0}))
  if [ $rc -ne 0 ]; then bad="$bad $t"; [ -z "$f" ] && failed=$((failed + 1)); fi
done
[ -n "$bad" ] && echo "failing test binaries:$bad"
echo "$passed passed, $failed failed, $skipped skipped"
[ -z "$bad" ]
