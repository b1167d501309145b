#!/bin/sh
# tools/quickstart.sh — install what is missing, build, and run the main job on a bundled example:
# mocapd live, a synthetic signer recording in the seed's HTR format replayed through mocap-feed
# in real time, mocap-sub showing the bands and events live and recording every message, then
# everything stopped cleanly; finally the same file cleaned offline with a per-region summary.
# Endpoints are ipc:// sockets in out/run/, so nothing else on the machine is disturbed.
set -eu
cd "$(dirname "$0")/.."
sh tools/deps.sh
BUILD=${BUILD:-build}
[ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" >/dev/null
meson compile -C "$BUILD" >/dev/null
B="$BUILD/client"
SECONDS_OF_SIGNING=${QUICKSTART_SECONDS:-12}
mkdir -p out/run
RUN="$(pwd)/out/run"
IN="ipc://$RUN/ingest" PUB="ipc://$RUN/publish" CTL="ipc://$RUN/control"

echo "== mocap-synth: ${SECONDS_OF_SIGNING} s of a signer, 20 joints at 120 Hz, as HTR -> out/signer.htr"
"$B/mocap-synth" --format htr --duration "$SECONDS_OF_SIGNING" --seed 1 -o out/signer.htr

echo "== mocapd: starting (ingest $IN)"
"$BUILD/daemon/mocapd" --ingest "$IN" --publish "$PUB" --control "$CTL" 2>out/mocapd.log &
DAEMON=$!
# Record everything, and show the bands (every 0.1 s, one line in 20 here) and the events live.
"$B/mocap-sub" --endpoint "$PUB" --until-end --ndjson -o out/live.ndjson 2>out/sub.log &
REC=$!
"$B/mocap-sub" --endpoint "$PUB" --topic event. --topic bands. --human --until-end 2>/dev/null |
	awk 'NR <= 3 || /event/ || NR % 20 == 0' &
SHOW=$!
# Set after the background jobs start: subshells must not inherit it.
trap 'kill $DAEMON $REC $SHOW 2>/dev/null || true' EXIT INT TERM
"$B/mocap-ctl" --endpoint "$CTL" --timeout 5000 status >/dev/null
sleep 0.5
echo "== mocap-feed: replaying out/signer.htr in real time"
"$B/mocap-feed" --endpoint "$IN" out/signer.htr
wait $REC
wait $SHOW || true
echo "== mocap-ctl status:"
"$B/mocap-ctl" --endpoint "$CTL" status
kill -TERM $DAEMON
wait $DAEMON
trap - EXIT INT TERM
echo "== mocapd stopped cleanly; $(wc -l < out/live.ndjson) messages recorded in out/live.ndjson, by topic:"
cut -d'"' -f4 out/live.ndjson | sort | uniq -c

echo "== the same recording offline (mocap-clean), with what each frequency region held:"
"$B/mocap-clean" out/signer.htr --csv -o out/signer_clean.csv -q --summary
