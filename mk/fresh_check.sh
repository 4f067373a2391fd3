#!/bin/sh
# make fresh-check: what a user's first `make test` on a fresh Debian 12 machine does. Removes
# the -dev packages the Makefile names (apt-get remove, as root), clones the committed HEAD into
# a scratch folder, runs `make test` there once, and then puts back every package the removal
# took (the removal also takes packages that depend on them, such as python3-dev).
# Usage: sh mk/fresh_check.sh TARGET PACKAGE...   (TARGET is the make goal, normally test)
set -u
target=$1; shift
if [ "$(id -u)" != 0 ]; then echo "fresh-check: must run as root (it removes and reinstalls Debian packages)" >&2; exit 2; fi
dev=""; for p in "$@"; do case $p in *-dev) dev="$dev $p";; esac; done
installed=""; for p in $dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && installed="$installed $p"; done
# Everything apt would remove with them, so it can be put back afterwards.
taken=$(apt-get -s remove $installed 2>/dev/null | sed -n 's/^Remv \([^ ]*\) .*/\1/p' | tr '\n' ' ')
restore() {
  [ -z "$taken" ] && return 0
  missing=""; for p in $taken; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"; done
  [ -z "$missing" ] && return 0
  echo "fresh-check: reinstalling what the removal took:$missing"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null ||
    echo "fresh-check: WARNING: could not reinstall:$missing" >&2
}
scratch=$(mktemp -d /tmp/commap-fresh.XXXXXX)
trap 'restore; rm -rf "$scratch"' EXIT INT TERM
echo "fresh-check: removing:$installed"
[ -n "$taken" ] && echo "fresh-check: apt also removes: $taken"
if [ -n "$installed" ]; then
  DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq $installed >/dev/null || { echo "fresh-check: apt-get remove failed" >&2; exit 1; }
fi
for p in $dev; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    echo "fresh-check: $p is still installed" >&2; exit 1; fi
done
echo "fresh-check: none of the -dev packages is installed; cloning $(git rev-parse --short HEAD) (committed work only)"
git clone -q "$(pwd)" "$scratch/commap" || exit 1
start=$(date +%s)
# As a user runs it: not under this make's jobserver (it would fall back to -j1).
(cd "$scratch/commap" && env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make $target) > "$scratch/make.log" 2>&1; rc=$?
secs=$(( $(date +%s) - start ))
mkdir -p build; cp "$scratch/make.log" build/fresh-check.log
tail -n 5 "$scratch/make.log"
if [ $rc -eq 0 ]; then
  echo "fresh-check: PASSED: the first 'make $target' in a fresh clone without the packages took ${secs} s (log: build/fresh-check.log)"
else
  echo "fresh-check: FAILED (exit $rc) after ${secs} s; log: build/fresh-check.log" >&2
fi
exit $rc
