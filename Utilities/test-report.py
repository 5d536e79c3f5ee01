#!/usr/bin/env python3
"""The browser test of `smsm report` (issue 27): makes a phantom result, writes its report, and opens the page in
Debian's headless chromium with every network address unreachable.

Checks: the page loads without JavaScript errors; the summary tables are filled from the embedded JSON; the NiiVue
viewer draws (its first frame holds pixels of the outline colours, and so does a screenshot of the page's top);
nothing is loaded from anywhere but the page. Writes WORK/report.html and WORK/report.png (the README's picture).

Usage: test-report.py --smsm PATH [--work DIR] [--static-only]
Exit 0, 1 on a failed check, 77 (skip) when chromium is missing.
"""
import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

SKIP = 77


def run(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if result.returncode != 0:
        print("test-report: failed: %s\n%s%s" % (" ".join(command), result.stdout, result.stderr))
        sys.exit(1)
    return result.stdout


def read_png(path):
    """RGB(A) 8-bit PNG (what chromium writes) -> (width, height, channels, rows of bytes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert depth == 8 and colour in (2, 6) and interlace == 0, "unexpected PNG format %s" % (header,)
    channels = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = previous[x]
            c = previous[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + a) & 255
            elif kind == 2:
                line[x] = (line[x] + b) & 255
            elif kind == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        previous = line
    return width, height, channels, rows


def chromium_command(chromium, extra):
    # Every host resolves to nothing and every connection goes to a closed proxy: a page that needed the network
    # would fail to load its resources (and the page counts them anyway).
    return [chromium, "--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--hide-scrollbars",
            "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
            "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9", "--no-first-run",
            "--virtual-time-budget=20000"] + extra


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--smsm", required=True)
    parser.add_argument("--work", default="report-test")
    parser.add_argument("--static-only", action="store_true", help="build without NiiVue: check the static page")
    args = parser.parse_args()
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    smsm = args.smsm
    run([smsm, "phantom", "lv", "-o", os.path.join(work, "sample"), "--size", "64", "--spacing", "2"])
    run([smsm, "phantom", "lv", "-o", os.path.join(work, "patient"), "--size", "64", "--spacing", "2", "--seed", "7",
         "--rotate", "8"])
    run([smsm, "generate", os.path.join(work, "sample", "segmentation.nii.gz"), "--image",
         os.path.join(work, "sample", "image.nii.gz"), "--preset", "ventricle", "-o", os.path.join(work, "model.vtp")])
    summary = run([smsm, "segment", os.path.join(work, "model.vtp"), os.path.join(work, "patient", "image.nii.gz"),
                   "-o", os.path.join(work, "result.nii.gz"), "--json"])
    with open(os.path.join(work, "summary.json"), "w") as f:
        f.write(summary)
    score = json.loads(summary)["quality"]["score"]
    # segment --report writes the same kind of page in the same run.
    direct = os.path.join(work, "segment-report.html")
    run([smsm, "segment", os.path.join(work, "model.vtp"), os.path.join(work, "patient", "image.nii.gz"),
         "-o", os.path.join(work, "result-direct.nii.gz"), "--report", direct])
    html = os.path.join(work, "report.html")
    out = run([smsm, "report", os.path.join(work, "patient", "image.nii.gz"), "--segmentation",
               os.path.join(work, "result.nii.gz"), "--reference", os.path.join(work, "patient", "segmentation.nii.gz"),
               "--summary", os.path.join(work, "summary.json"), "--title", "Left ventricle phantom", "-o", html])
    viewer = "with the NiiVue viewer" in out
    failures = []
    if viewer == args.static_only:
        failures.append("smsm report says %r" % out.strip())
    # Bad inputs: one-line errors, exit 1, no page.
    with open(os.path.join(work, "not-json.txt"), "w") as f:
        f.write("Dice 0.97\n")
    for option, value, expected in (("--summary", os.path.join(work, "not-json.txt"), "is not the JSON"),
                                    ("--niivue", os.path.join(work, "missing.js"), "Cannot read the NiiVue bundle")):
        bad = subprocess.run([smsm, "report", os.path.join(work, "patient", "image.nii.gz"), "--segmentation",
                              os.path.join(work, "result.nii.gz"), option, value, "-o",
                              os.path.join(work, "bad.html")], capture_output=True, text=True)
        if bad.returncode != 1 or expected not in bad.stderr or os.path.exists(os.path.join(work, "bad.html")):
            failures.append("%s %s: exit %d, %r" % (option, value, bad.returncode, bad.stderr.strip()))
    if chromium is None:
        for failure in failures:
            print("test-report: FAILED: " + failure)
        if failures:
            return 1
        print("test-report: chromium is not installed (apt-get install chromium): the browser checks are skipped")
        return SKIP
    if '<script type="application/json" id="summary-json">' not in open(direct, encoding="utf-8").read():
        failures.append("segment --report wrote no summary into its page")
    page = open(html, encoding="utf-8").read()
    # No address outside the page in an element that loads something.
    outside = re.findall(r"""<(?:script|img|link|iframe|source|video|audio)[^>]+(?:src|href)=["']?(?!data:)[a-z]+:""",
                         page, re.I)
    if outside:
        failures.append("the page loads from elsewhere: %s" % outside[:3])

    # The DOM after the scripts ran (with a console-error counter injected before everything else).
    probe = os.path.join(work, "probe.html")
    with open(probe, "w", encoding="utf-8") as f:
        f.write(page.replace("<head>", "<head>\n<script>window.__errors = [];"
                             "window.addEventListener('error', function (e) { window.__errors.push(String(e.message)); "
                             "document.documentElement.dataset.errors = window.__errors.join(' | '); });"
                             "window.addEventListener('unhandledrejection', function (e) { "
                             "window.__errors.push(String(e.reason)); "
                             "document.documentElement.dataset.errors = window.__errors.join(' | '); });</script>", 1))
    dom = subprocess.run(chromium_command(chromium, ["--dump-dom", "file://" + probe]), capture_output=True, text=True,
                         timeout=300).stdout
    errors = re.search(r'<html[^>]*data-errors="([^"]*)"', dom)
    if errors:
        failures.append("JavaScript errors: %s" % errors.group(1))
    if "score %.2f" % score not in dom:
        failures.append("the verdict does not give the quality score %.2f" % score)
    if "<th>confident contour share</th>" not in dom or "<th>mutual information</th>" not in dom:
        failures.append("the quality and placement tables are not filled")
    body = re.search(r"<body([^>]*)>", dom)
    attributes = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body.group(1))) if body else {}
    print("test-report: body attributes %s" % attributes)
    if viewer:
        if attributes.get("viewer") != "drawn":
            failures.append("the viewer did not draw (data-viewer=%r)" % attributes.get("viewer"))
        elif int(attributes.get("overlay-pixels", "0")) < 200:
            failures.append("the viewer's first frame has %s overlay pixels" % attributes.get("overlay-pixels"))
        if attributes.get("resources", "x") != "0":
            failures.append("the page loaded %s resources from elsewhere" % attributes.get("resources"))

    # A screenshot of the page's top: title, verdict and the viewer (or, without it, the first pictures).
    shot = os.path.join(work, "report.png")
    subprocess.run(chromium_command(chromium, ["--window-size=1280,900", "--screenshot=" + shot, "file://" + html]),
                   capture_output=True, timeout=300)
    if not os.path.exists(shot):
        failures.append("chromium wrote no screenshot")
    else:
        width, height, channels, rows = read_png(shot)
        coloured = 0
        for line in rows:
            for x in range(0, width * channels, channels):
                r, g, b = line[x], line[x + 1], line[x + 2]
                coloured += (g > r + 50 and g > b + 50) or (r > g + 50 and r > b + 50)
        print("test-report: screenshot %d x %d, %d pixels of the outline colours" % (width, height, coloured))
        if coloured < 200:
            failures.append("the screenshot shows %d pixels of the outline colours" % coloured)
    for failure in failures:
        print("test-report: FAILED: " + failure)
    if not failures:
        print("test-report: passed (%s)" % ("viewer and static pictures" if viewer else "static pictures only"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
