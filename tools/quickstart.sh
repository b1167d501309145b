#!/bin/sh
# tools/quickstart.sh — install what is missing, build, and run the main job on a bundled example:
# a synthetic signer recording (mocap-synth) cleaned by the engine (mocap-clean), with a summary
# of what each frequency region held. Output goes to ./out/.
set -eu
cd "$(dirname "$0")/.."
sh tools/deps.sh
BUILD=${BUILD:-build}
[ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" >/dev/null
meson compile -C "$BUILD" >/dev/null
mkdir -p out
B="$BUILD/client"
echo "== mocap-synth: 60 s of a signer, 58 markers at 120 Hz, with occlusion gaps -> out/signer.csv"
"$B/mocap-synth" --markers 58 --duration 60 --gaps --seed 1 -o out/signer.csv
echo "== mocap-clean: zero-phase (settled) cleaning -> out/signer_clean.csv, messages -> out/signer.ndjson"
"$B/mocap-clean" out/signer.csv --csv --tier settled -o out/signer_clean.csv -q
"$B/mocap-clean" out/signer.csv --ndjson -o out/signer.ndjson -q --summary
echo "== first cleaned rows (time, Hips x y z speed accel, ...):"
head -n 3 out/signer_clean.csv | cut -c 1-160
echo "== $(wc -l < out/signer.ndjson) messages in out/signer.ndjson, by topic:"
cut -d'"' -f4 out/signer.ndjson | sort | uniq -c
