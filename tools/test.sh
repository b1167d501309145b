#!/bin/sh
# tools/test.sh — install what is missing, build, run the whole test suite; the last line reads
# "N passed, M failed". Options: --asan (AddressSanitizer + UBSan build in build-asan),
# --slow (also the slow suite). Environment: BUILD (build directory, default build).
set -eu
cd "$(dirname "$0")/.."
asan=0
setup=default
for a in "$@"; do
	case "$a" in
	--asan) asan=1 ;;
	--slow) setup=slow ;;
	-h|--help) sed -n '2,5p' "$0"; exit 0 ;;
	*) echo "tools/test.sh: unknown option '$a'" >&2; exit 2 ;;
	esac
done
sh tools/deps.sh
if [ $asan = 1 ]; then
	BUILD=${BUILD:-build-asan}
	[ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" -Db_sanitize=address,undefined -Db_lundef=false >/dev/null
else
	BUILD=${BUILD:-build}
	[ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" >/dev/null
fi
meson setup --reconfigure "$BUILD" >/dev/null
meson compile -C "$BUILD"
log="$BUILD/test-summary.txt"
rc=0
meson test -C "$BUILD" --setup "$setup" --print-errorlogs --num-processes 2 >"$log" 2>&1 || rc=$?
cat "$log"
ok=$(sed -n 's/^Ok: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
fail=$(sed -n 's/^Fail: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
xpass=$(sed -n 's/^Unexpected Pass: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
tout=$(sed -n 's/^Timeout: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
skip=$(sed -n 's/^Skipped: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
ok=${ok:-0}; fail=${fail:-0}; xpass=${xpass:-0}; tout=${tout:-0}; skip=${skip:-0}
failed=$((fail + xpass + tout))
if [ "$rc" -ne 0 ] && [ "$failed" -eq 0 ]; then failed=1; fi
if [ "$skip" -gt 0 ]; then
	echo "$ok passed, $failed failed, $skip skipped"
else
	echo "$ok passed, $failed failed"
fi
[ "$failed" -eq 0 ]
