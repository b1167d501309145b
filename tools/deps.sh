#!/bin/sh
# tools/deps.sh — install the Debian packages mocapd needs to build and test, if any is missing.
# Safe to run again: it only calls apt-get when something is absent.
set -eu
PKGS="gcc libc6-dev pkg-config meson ninja-build libzmq3-dev libfftw3-dev libjansson-dev
libsystemd-dev scdoc python3 python3-numpy python3-scipy python3-jsonschema python3-zmq
libwebsockets-dev chromium
parallel slurm-wlm munge"
# --fuzz: also clang-14 and libFuzzer for the -Dfuzz=true build (tests/fuzz, tools/fuzz.sh); the
# normal build and the suite do not need them
FUZZ_PKGS=""
[ "${1:-}" = "--fuzz" ] && FUZZ_PKGS="clang-14 libfuzzer-14-dev libclang-rt-14-dev"
missing=""
for p in $PKGS $FUZZ_PKGS; do
	if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
		missing="$missing $p"
	fi
done
# node and npm (the browser tests): Debian's nodejs and npm, unless a node and an npm are already
# on PATH (e.g. a nodejs package from another repository, which conflicts with Debian's npm)
command -v node >/dev/null 2>&1 || missing="$missing nodejs"
command -v npm >/dev/null 2>&1 || missing="$missing npm"
[ -z "$missing" ] && exit 0
echo "mocapd: installing:$missing" >&2
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >&2
# shellcheck disable=SC2086
$SUDO apt-get install -y -q --no-install-recommends $missing >&2
