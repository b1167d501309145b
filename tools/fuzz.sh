#!/bin/sh
# tools/fuzz.sh — a libFuzzer campaign over every harness in tests/fuzz, one after another, and a
# table: execs, exec/s, coverage (cov/ft from libFuzzer's final status line), crashes, leaks.
# Each harness runs until --runs executions or --max-time seconds, whichever comes first (the
# issue's rule: 10 M or 20 min). Needs a build made with -Dfuzz=true (bench/README.md, "Fuzzing").
#
#   tools/fuzz.sh [-C BUILD] [--runs N] [--max-time S] [--out DIR] [--no-per-file] [HARNESS...]
#
# After formats and xdf it prints the edges their final corpus reaches in each formats/ file.
# FUZZ_RUNS, FUZZ_MAX_TIME and FUZZ_OUT set the defaults of --runs, --max-time and --out (for the
# meson benchmarks, which pass only -C).
#
# Corpora: DIR/<harness> keeps what libFuzzer adds (a second campaign goes on from there); it is
# seeded at each start from tests/fuzz/corpus/<harness> (committed: hand-made seeds and
# regression inputs), from the bad-file corpus tests/formats/bad and the fixtures tests/formats/c3d
# and tests/formats/xdf, and from
# the real recordings in ../shared/data ($MOCAP_SHARED): small files whole, big ones as their
# first 8 KiB cut at a line end (text) — copies made here, never committed; ingest messages from
# mocap-feed --dry-run of those recordings. Findings (crash-, leak-, timeout-, oom-) go to
# DIR/findings/; exit 1 when there is any. Run it under nice: nice -n 10 tools/fuzz.sh.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-fuzz"
runs=${FUZZ_RUNS:-10000000}
maxt=${FUZZ_MAX_TIME:-1200}
out=${FUZZ_OUT:-}
per_file=1
while [ $# -gt 0 ]; do
	case "$1" in
	-C) build=$2; shift 2 ;;
	--runs) runs=$2; shift 2 ;;
	--max-time) maxt=$2; shift 2 ;;
	--out) out=$2; shift 2 ;;
	--no-per-file) per_file=""; shift ;;
	-h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
	-*) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
	*) break ;;
	esac
done
all="frame_diff ingest config ctl web formats xdf"
harnesses=${*:-$all}
build=$(cd "$build" 2>/dev/null && pwd) || { echo "fuzz.sh: no build directory '$build'" >&2; exit 2; }
[ -n "$out" ] || out="$build/fuzz-campaign"
shared=${MOCAP_SHARED:-$root/../shared}
data="$shared/data"
[ -d "$data" ] || echo "fuzz.sh: $data not found: seeding from the repository only" >&2
mkdir -p "$out/findings"
feed="$build/client/mocap-feed"

# one seed file: an optional first byte (printf octal escape), then the file or its head
seed() { # dir name prefix file
	if [ "$(wc -c < "$4")" -le 8192 ]; then
		{ printf "$3"; cat "$4"; } > "$1/$2"
	elif LC_ALL=C grep -q -m1 -a '[^[:print:][:space:]]' "$4" 2>/dev/null; then
		{ printf "$3"; head -c 8192 "$4"; } > "$1/$2"        # binary: the first 8 KiB
	else
		{ printf "$3"; head -c 8192 "$4" | sed '$d'; } > "$1/$2"  # text: whole lines
	fi
}
fmt_byte() { # extension -> the formats harness's first byte (fmt_format)
	case "$(echo "$1" | tr 'A-Z' 'a-z')" in
	csv) echo '\001' ;; htr) echo '\002' ;; bvh) echo '\003' ;; trc) echo '\004' ;;
	c3d) echo '\005' ;; gtr) echo '\006' ;; xdf) echo '\007' ;; *) echo '\000' ;;
	esac
}
seed_dir() { # harness -> fills $out/seeds-<harness>
	d="$out/seeds-$1"
	rm -rf "$d"
	mkdir -p "$d"
	case "$1" in
	formats)
		for f in "$root"/tests/formats/bad/* "$root"/tests/formats/c3d/*.c3d \
			"$root"/tests/formats/xdf/*.xdf "$data"/*/*; do
			[ -f "$f" ] || continue
			ext=${f##*.}
			case "$ext" in md|txt|EXPECTED|LICENSE) continue ;; esac
			seed "$d" "$(basename "$f")" "$(fmt_byte "$ext")" "$f"
		done ;;
	xdf)
		for f in "$root"/tests/formats/bad/*.xdf "$root"/tests/formats/xdf/*.xdf "$data"/xdf/*.xdf; do
			[ -f "$f" ] && seed "$d" "$(basename "$f")" "" "$f"
		done ;;
	ingest|frame_diff)
		# real messages: the stream line and a few frames of each recording
		[ -x "$feed" ] || { echo "fuzz.sh: no $feed: ingest seeds from the repository only" >&2; return 0; }
		for f in "$data"/*/*; do
			case "$f" in *.md|*LICENSE) continue ;; esac
			b=$(basename "$f")
			"$feed" --dry-run --fast "$f" 2>/dev/null | head -n 4 > "$d/.msgs" || true
			i=0
			while IFS= read -r line; do
				if [ "$1" = ingest ]; then
					# first byte: markers - 1 (mod 64), as the harness reads it
					n=$(printf '%s' "$line" | grep -o '\],\[' | wc -l)
					printf "\\$(printf '%03o' $(( n % 64 )))%s" "$line" > "$d/$b.$i"
				elif [ $i -gt 0 ]; then
					printf '%s' "$line" > "$d/$b.$i"
				fi
				i=$((i + 1))
			done < "$d/.msgs"
			rm -f "$d/.msgs"
		done ;;
	esac
}

# edges reached per source file of formats/ by the final corpus (libFuzzer -print_coverage=1:
# covered edges of the functions reached, out of those functions' edges; never-reached functions
# are not counted), so that every reader is seen to be reached
cover() {
	ASAN_OPTIONS=detect_leaks=0 "$build/tests/fuzz/fuzz-$1" -runs=0 -print_coverage=1 \
		"$out/$1" "$out/seeds-$1" "$root/tests/fuzz/corpus/$1" > "$out/$1.cov" 2>&1 || true
	grep '^COVERED_FUNC:' "$out/$1.cov" | grep '/formats/' | awk '{
		split($5, e, "/"); f = $NF; sub(/:[0-9]+$/, "", f); sub(/.*\/formats\//, "formats/", f)
		cov[f] += e[1]; tot[f] += e[2]; fn[f]++ }
		END { for (f in cov) printf "    %-26s %5d / %5d edges in %3d functions\n", f, cov[f], tot[f], fn[f] }' |
		sort
}

printf '%-11s %10s %9s %6s %7s %7s %5s %s\n' harness execs exec/s cov ft crashes leaks time_s
bad=0
for h in $harnesses; do
	bin="$build/tests/fuzz/fuzz-$h"
	[ -x "$bin" ] || { echo "fuzz.sh: no $bin (configure with -Dfuzz=true)" >&2; exit 2; }
	seed_dir "$h"
	mkdir -p "$out/$h"
	maxlen=""
	case "$h" in formats|xdf) maxlen="-max_len=8193" ;; esac
	log="$out/$h.log"
	t0=$(date +%s)
	touch "$out/.start-$h"
	rc=0
	# shellcheck disable=SC2086
	ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:${ASAN_OPTIONS:-}" \
	UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
		"$bin" -runs="$runs" -max_total_time="$maxt" -print_final_stats=1 -timeout=25 $maxlen \
		-artifact_prefix="$out/findings/$h-" "$out/$h" "$out/seeds-$h" \
		"$root/tests/fuzz/corpus/$h" > "$log" 2>&1 || rc=$?
	t1=$(date +%s)
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
	eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
	last=$(grep -E '^#[0-9]+' "$log" | grep 'cov:' | tail -n 1)
	cov=$(echo "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
	ft=$(echo "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
	crashes=$(find "$out/findings" -newer "$out/.start-$h" \( -name "$h-crash-*" -o \
		-name "$h-timeout-*" -o -name "$h-oom-*" \) | wc -l)
	leaks=$(find "$out/findings" -newer "$out/.start-$h" -name "$h-leak-*" | wc -l)
	if [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ] && [ "$leaks" -eq 0 ]; then
		crashes=1   # it died without an artifact: see the log
	fi
	[ "$crashes" -eq 0 ] && [ "$leaks" -eq 0 ] || bad=1
	# libFuzzer's figure is whole execs per whole second (0 for a run under 1 s)
	[ "${eps:-0}" -gt 0 ] 2>/dev/null || eps=$(( ${execs:-0} / ( t1 > t0 ? t1 - t0 : 1 ) ))
	printf '%-11s %10s %9s %6s %7s %7s %5s %s\n' "$h" "${execs:-?}" "${eps:-?}" "${cov:-?}" \
		"${ft:-?}" "$crashes" "$leaks" "$((t1 - t0))"
	case "$h" in formats|xdf) [ -n "$per_file" ] && cover "$h" ;; esac
done
echo "logs, corpora and findings: $out"
[ "$bad" -eq 0 ] || { echo "fuzz.sh: findings in $out/findings: make each a regression file in tests/fuzz/corpus/<harness>/ and fix it" >&2; exit 1; }
