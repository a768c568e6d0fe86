#!/bin/sh
# expect_output.sh PREFIX PROGRAM...: runs PROGRAM; passes when it exits 0
# and its whole output (stdout and stderr) is one line starting with PREFIX.
set -u
prefix=$1
shift
out=$("$@" 2>&1) || { echo "$*: failed: $out" >&2; exit 1; }
echo "$out"
case "$out" in
  *"
"*) echo "more than one line of output" >&2; exit 1 ;;
  "$prefix"*) exit 0 ;;
esac
echo "expected a line starting with '$prefix'" >&2
exit 1
