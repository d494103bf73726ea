#!/usr/bin/python3
"""`myxo produce` + `myxo gallery` end to end, checked in headless Chromium (issue 16).

Produces two short movies (demo and movie-2.4, 0.5 simulated min each), checks the table and
that a second call skips both, writes the gallery, and opens it from file:// in Debian's
chromium: every <video> must load its metadata with a duration > 0, every <img> must load, the
page must not scroll sideways at phone width (390 px), and the screenshot must be a non-blank
PNG. A negative control then breaks a movie and deletes a poster in a copy of the folder and
requires the page to report both failures, so the check cannot pass by not looking.

Usage: gallery_test.py MYXO SCRATCH [SCREENSHOT_COPY]. Chromium missing: fails, unless
MYXO_SKIP_BROWSER=1 (exit 77, CTest's skip code)."""
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile

MYXO, SCRATCH = sys.argv[1], sys.argv[2]
SHOT_COPY = sys.argv[3] if len(sys.argv) > 3 else None
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(args, **kw):
    p = subprocess.run(args, capture_output=True, text=True, timeout=300, **kw)
    return p.returncode, p.stdout + p.stderr


def chromium(url, *extra):
    """Runs chromium once with a new empty profile; returns stdout."""
    with tempfile.TemporaryDirectory(dir=SCRATCH) as prof:
        p = subprocess.run([BROWSER] + FLAGS + ["--user-data-dir=" + prof] + list(extra) + [url],
                           capture_output=True, text=True, timeout=120)
    return p.stdout


def media_check(dom):
    m = re.search(r'<p id="media-check"([^>]*)>([^<]*)', dom)
    if not m:
        return {}, ""
    return dict(re.findall(r'data-([a-z]+)="([^"]*)"', m.group(1))), m.group(2)


shutil.rmtree(SCRATCH, ignore_errors=True)
os.makedirs(SCRATCH)
out = os.path.join(SCRATCH, "g")
produce = [MYXO, "produce", "demo", "movie-2.4", "--out", out, "--duration", "0.5", "--calibrate", "1",
           "--report-every", "5"]
rc, log = run(produce)
print(log)
check(rc == 0, "produce exits 0 (got %d)" % rc)
check("estimated wall time" in log and "[1/2] demo: start" in log, "produce prints its plan, estimate and progress")
rows = {r["movie"]: r for r in csv.DictReader(open(os.path.join(out, "produce.csv")))}
check(sorted(rows) == ["demo", "movie-2.4"], "produce.csv has the two movies: %s" % sorted(rows))
for name, r in rows.items():
    check(r["status"] == "complete", "%s: status complete (%s)" % (name, r["status"]))
    check(abs(float(r["simulated [min]"]) - 0.5) < 1e-9, "%s: simulated 0.5 min (%s)" % (name, r["simulated [min]"]))
    check(int(r["accepted steps"]) > 100 and r["integrator"] == "dopri5", "%s: steps and integrator recorded" % name)
    for col in ("trajectory [bytes]", "movie [bytes]", "poster [bytes]"):
        check(int(r[col]) > 1000, "%s: %s = %s" % (name, col, r[col]))
check(os.path.exists(os.path.join(out, "produce.md")), "produce.md written")

rc, log2 = run(produce)
rows2 = {r["movie"]: r for r in csv.DictReader(open(os.path.join(out, "produce.csv")))}
check(rc == 0 and all(r["status"] == "skipped" for r in rows2.values()),
      "second produce skips both complete movies: %s" % [r["status"] for r in rows2.values()])
runs = [l for l in open(os.path.join(out, "demo", "produce.log")) if l.startswith("$ " + MYXO + " run ")]
check(len(runs) == 1, "the second produce ran no simulation (%d run commands in demo/produce.log)" % len(runs))

rc, glog = run([MYXO, "gallery", out])
check(rc == 0, "gallery exits 0: " + glog.strip())
page = open(os.path.join(out, "index.html")).read()
check(page.count("<video controls") == 2, "two <video controls> on the page")
check("Not produced yet" in page and "movie-2.6" in page and "estimated" in page,
      "unproduced shipped movies listed with an estimate")
check("http://" not in page and "https://" not in page and "<link" not in page, "no external resources")
check(all(re.search(r'alt="[^"]+"', t) for t in re.findall(r"<img[^>]*>", page)), "every image has alt text")

BROWSER = shutil.which("chromium")
if BROWSER is None:
    if os.environ.get("MYXO_SKIP_BROWSER") == "1":
        print("SKIP browser checks: chromium not found and MYXO_SKIP_BROWSER=1")
        sys.exit(1 if failures else 77)
    check(False, "chromium not found on PATH: apt-get install -y chromium (or set MYXO_SKIP_BROWSER=1)")
    sys.exit(1)

url = "file://" + os.path.abspath(os.path.join(out, "index.html"))
dom = chromium(url, "--virtual-time-budget=8000", "--dump-dom")
attrs, text = media_check(dom)
print("media check:", attrs, text)
n_media = len(re.findall(r"<(?:video|img)\b", page))
check(attrs.get("done") == "1" and attrs.get("failed") == "0" and attrs.get("ok") == str(n_media),
      "every video and image loaded (%s of %d)" % (attrs.get("ok"), n_media))
durations = [float(d) for d in re.findall(r'<video[^>]*data-duration="([^"]*)"', dom)]
check(len(durations) == 2 and all(d > 0 for d in durations), "both videos have a duration > 0: %s" % durations)

phone = chromium(url, "--virtual-time-budget=8000", "--window-size=390,844", "--dump-dom")
pa, _ = media_check(phone)
check(pa.get("overflow") == "0", "no sideways scrolling at phone width (scroll/inner width %s)" % pa.get("widths"))

shot = os.path.join(SCRATCH, "gallery.png")
chromium(url, "--virtual-time-budget=8000", "--window-size=1280,1600", "--screenshot=" + shot)
try:
    from PIL import Image
    im = Image.open(shot).convert("RGB")
    colours = len(im.getcolors(1 << 24) or [])
    lo, hi = zip(*im.getextrema())
    check(im.size == (1280, 1600) and colours > 50 and max(hi) - min(lo) > 100,
          "screenshot is a non-blank PNG (%dx%d, %d colours)" % (im.size + (colours,)))
except (OSError, ImportError) as e:
    check(False, "screenshot readable as PNG: %s" % e)
if SHOT_COPY and not failures:
    shutil.copyfile(shot, SHOT_COPY)

# Negative control: a broken movie and a missing poster must show up as failures.
bad = os.path.join(SCRATCH, "broken")
shutil.copytree(out, bad)
with open(os.path.join(bad, "demo", "movie.mp4"), "wb") as f:
    f.write(b"not an mp4 " * 100)
os.remove(os.path.join(bad, "movie-2.4", "poster.png"))
ba, btext = media_check(chromium("file://" + os.path.abspath(os.path.join(bad, "index.html")),
                                 "--virtual-time-budget=8000", "--dump-dom"))
print("broken copy:", ba, btext)
check(ba.get("done") == "1" and int(ba.get("failed", "0")) == 2 and "demo/movie.mp4" in btext
      and "movie-2.4/poster.png" in btext,
      "a broken movie and a missing poster are reported (%s failed)" % ba.get("failed"))

print("%d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
