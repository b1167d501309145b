#!/usr/bin/python3
"""mocap-clean --elan: the CSV obeys ELAN's time-series CSV rules as its reader applies them
(first row a '#' comment header; comma-separated, no quoted fields; time in seconds with fixed
decimals on every row; NaN for missing; same column count everywhere), its numbers equal the
settled tier of mocap-clean --csv to the 6 written decimals, the tsconf is well-formed XML with one
track per data column (provider, time column, units, range from the data, colour), "Continuous
Rate" only for a whole-number rate, and --eaf writes an .eaf linking both files.
Usage: check_elan.py MOCAP_SYNTH MOCAP_CLEAN"""
import math
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

synth, clean = sys.argv[1:3]
check = pyutil.Checks()


TIME = re.compile(r"^\d+\.\d{6}$")
NUM = re.compile(r"^(-?\d+\.\d{6}|NaN)$")
with tempfile.TemporaryDirectory() as tmp:
    rec = os.path.join(tmp, "signer.csv")
    subprocess.run([synth, "--duration", "8", "--gaps", "--seed", "3", "-o", rec], check=True)
    out = os.path.join(tmp, "elan")
    os.mkdir(out)
    subprocess.run([clean, rec, "--elan", "--eaf", "--elan-raw", "-o", out, "-q"], check=True)
    names = sorted(os.listdir(out))
    check(names == ["signer.csv", "signer.eaf", "signer_tsconf.xml"], "files: %s" % names)
    with open(os.path.join(out, "signer.csv")) as f:
        rows = f.read().splitlines()
    header = rows[0]
    check(header.startswith("#time,") and '"' not in header, "first row is a '#' comment header")
    cols = header[1:].split(",")
    check(len(cols) == 1 + 7 * 20, "%d columns: time + 7 per marker for 20 markers" % len(cols))
    bad_time = bad_num = bad_len = quoted = 0
    times = []
    nan_cells = 0
    for r in rows[1:]:
        cells = r.split(",")
        quoted += '"' in r
        bad_len += len(cells) != len(cols)
        bad_time += not TIME.match(cells[0])
        bad_num += sum(1 for c in cells[1:] if not NUM.match(c))
        nan_cells += sum(1 for c in cells[1:] if c == "NaN")
        times.append(float(cells[0]))
    check(len(rows) - 1 == 960, "one row per frame (%d)" % (len(rows) - 1))
    check(bad_time == 0, "time in seconds with 6 fixed decimals on every row (%d bad)" % bad_time)
    check(all(b > a for a, b in zip(times, times[1:])), "time increases on every row")
    check(abs(times[1] - times[0] - 1 / 120) < 1e-6, "time step 1/120 s")
    check(bad_num == 0 and quoted == 0 and bad_len == 0,
          "cells are fixed-decimal numbers or NaN, none quoted, same count (%d %d %d)" % (bad_num, quoted, bad_len))
    check(nan_cells > 0, "missing samples are NaN (%d cells)" % nan_cells)
    # numbers = settled tier of --csv
    csv = subprocess.run([clean, rec, "--csv", "-q"], check=True, capture_output=True, text=True).stdout.splitlines()
    ch = csv[0].split(",")
    worst = 0.0
    for re_, rc in zip(rows[1:], csv[1:]):
        e = re_.split(",")
        c = rc.split(",")
        for k in range(20):
            for j in range(5):
                ev, cv = e[1 + 7 * k + j], c[1 + 5 * k + j]
                if ev == "NaN" or cv == "":
                    if (ev == "NaN") != (cv == ""):
                        worst = math.inf
                    continue
                worst = max(worst, abs(float(ev) - float(cv)))
    check(worst <= 5.1e-7, "values equal the settled tier of --csv to 6 decimals (max diff %.3g)" % worst)
    check(cols[1:8] == ["Hips_x", "Hips_y", "Hips_z", "Hips_speed", "Hips_accel", "Hips_raw_speed",
                        "Hips_raw_accel"] and ch[1:6] == ["Hips_x", "Hips_y", "Hips_z", "Hips_speed", "Hips_accel"],
          "column names")
    # tsconf
    t = ET.parse(os.path.join(out, "signer_tsconf.xml")).getroot()
    src = t.find("tracksource")
    tracks = src.findall("track")
    check(t.tag == "timeseries" and src.get("time-column") == "0" and
          src.get("sample-type") == "Continuous Rate", "tsconf: timeseries/tracksource, time column 0, Continuous Rate")
    check(src.get("source-url") == "file://" + os.path.join(out, "signer.csv"), "source-url is the CSV")
    prov = src.find("property")
    check(prov.get("key") == "provider" and
          prov.get("value") == "mpi.eudico.client.annotator.timeseries.csv.CSVServiceProvider", "CSV provider")
    check(len(tracks) == len(cols) - 1, "one track per data column (%d)" % len(tracks))
    ok = True
    for i, tr in enumerate(tracks):
        pos = tr.find("sample-position/pos")
        rng = tr.find("range")
        ok &= (tr.get("derivative") == "0" and tr.get("name") == cols[i + 1] and pos.get("col") == str(i + 1)
               and float(rng.get("min")) <= float(rng.get("max")) and tr.find("units").text in
               ("mm", "mm/s", "mm/s^2") and bool(re.match(r"^\d+,\d+,\d+$", tr.find("color").text)))
    check(ok, "every track: derivative 0, its column, units, range, colour")
    vals = [float(r.split(",")[1]) for r in rows[1:]]
    r0 = tracks[0].find("range")
    check(abs(float(r0.get("min")) - min(vals)) < 1e-6 and abs(float(r0.get("max")) - max(vals)) < 1e-6,
          "range from the data (Hips_x %s..%s)" % (r0.get("min"), r0.get("max")))
    e = ET.parse(os.path.join(out, "signer.eaf")).getroot()
    links = [l.get("LINK_URL") for l in e.findall("HEADER/LINKED_FILE_DESCRIPTOR")]
    check(e.tag == "ANNOTATION_DOCUMENT" and links == ["file://" + os.path.join(out, "signer.csv"),
                                                       "file://" + os.path.join(out, "signer_tsconf.xml")],
          "eaf links the CSV and the tsconf")
    # a rate that is not a whole number of Hz
    out2 = os.path.join(tmp, "elan2")
    os.mkdir(out2)
    subprocess.run([clean, rec, "--rate", "119.88", "--elan", "-o", out2, "-q"], check=True)
    t2 = ET.parse(os.path.join(out2, "signer_tsconf.xml")).getroot()
    check(t2.find("tracksource").get("sample-type") == "Discontinuous Rate", "119.88 Hz: Discontinuous Rate")
    check(sorted(os.listdir(out2)) == ["signer.csv", "signer_tsconf.xml"], "no eaf without --eaf")
    p = subprocess.run([clean, rec, "--elan", "-q"], capture_output=True, text=True)
    check(p.returncode == 2 and "DIRECTORY" in p.stderr, "--elan without -o DIR is a usage error")

check.finish()
