#!/usr/bin/env bash
# expect_exit.sh CODE REGEX COMMAND...: runs COMMAND, passes when it exits with CODE and its
# combined output matches REGEX (extended grep, fixed to one line).
code=$1 regex=$2
shift 2
out=$("$@" 2>&1)
rc=$?
echo "$out"
if [ "$rc" -ne "$code" ]; then echo "expected exit $code, got $rc"; exit 1; fi
if ! grep -qE -- "$regex" <<<"$out"; then echo "output does not match: $regex"; exit 1; fi
