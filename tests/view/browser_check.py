#!/usr/bin/env python3
"""browser_check.py - load transeg's pages in headless Chromium with the network off and
check what a person would see.

    browser_check.py view   TRANSEG WORKDIR           a plane cut into strips, and labels
    browser_check.py report TRANSEG WORKDIR           hand-made bench/eval/analyze JSON
    browser_check.py psb    TRANSEG WORKDIR DATA_DIR  a PSB mesh and a human .seg
    browser_check.py mesh   TRANSEG WORKDIR MESH SEG  any mesh and .seg (e.g. a transferred one)

Each check writes its page with `transeg view` or `transeg report`, has Chromium take a
screenshot and dump the DOM in one run, and asserts: the page's status line says "ok" (the
page records uncaught errors and console errors there), Chromium logged no uncaught error and
no network request, and the screenshot's pixels: a view page in unlit shading shows exactly
the legend's colours (one per segment or label) and no other large patch of colour; a
report's charts are drawn (the series colours cover a good part of the page).

Exit 0 on success, 1 on a failed check, 77 (skipped) when Chromium is not installed.
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

SKIP = 77


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def network_off_prefix():
    """`unshare -n` (a network namespace with nothing in it) where it works."""
    unshare = shutil.which("unshare")
    if unshare and subprocess.run([unshare, "-n", "true"], capture_output=True).returncode == 0:
        return [unshare, "-n"]
    return []


def run_page(chromium, page, png, size, hash_part="", webgl=True):
    """Screenshot and DOM of page (a file path); returns (dom, log)."""
    profile = png + ".profile"
    cmd = network_off_prefix() + [
        chromium, "--headless", "--no-sandbox", "--no-first-run", "--hide-scrollbars",
        "--disable-extensions", "--disable-background-networking", "--disable-sync",
        "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9",
        "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0",
        "--window-size=%d,%d" % size, "--virtual-time-budget=15000",
        "--screenshot=" + png, "--dump-dom"]
    # WebGL without a GPU: SwiftShader through ANGLE.
    cmd += ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"] if webgl else \
        ["--disable-gpu"]
    cmd.append("file://" + os.path.abspath(page) + hash_part)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    shutil.rmtree(profile, ignore_errors=True)
    if not os.path.exists(png):
        fail("chromium wrote no screenshot (exit %d):\n%s" % (proc.returncode, proc.stderr[-3000:]))
    return proc.stdout, proc.stderr


def check_status_and_log(dom, log, what):
    m = re.search(r'<div id="status"[^>]*data-status="([^"]*)"', dom)
    if not m:
        fail("%s: no #status in the page's DOM" % what)
    if m.group(1) != "ok":
        fail("%s: the page's status is %r" % (what, m.group(1)))
    for line in log.splitlines():
        if "CONSOLE" in line and "Uncaught" in line:
            fail("%s: uncaught error: %s" % (what, line))
        if re.search(r"net::ERR_|Failed to load resource", line):
            fail("%s: the page tried the network: %s" % (what, line))


def read_png(path):
    """(width, height, rows of (r, g, b)) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail("%s: not a PNG" % path)
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or color not in (2, 6) or interlace:
                fail("%s: PNG kind (depth %d, colour %d, interlace %d) not read here"
                     % (path, depth, color, interlace))
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * channels:x * channels + 3]) for x in range(width)])
        prev = line
    return width, height, rows


def colour_counts(rows):
    counts = {}
    for row in rows:
        for px in row:
            counts[px] = counts.get(px, 0) + 1
    return counts


def near(a, b, tol=3):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def hex_rgb(h):
    return tuple(int(h[i:i + 2], 16) for i in (1, 3, 5))


def legend_colours(dom):
    return {hex_rgb(h) for h in re.findall(r'class="sw" style="background:(#[0-9a-f]{6})"', dom)}


def large_colours(counts, min_pixels):
    """Colours other than the page's white/grey chrome covering at least min_pixels."""
    out = {}
    for c, n in counts.items():
        if n >= min_pixels and max(c) - min(c) > 20:
            out[c] = n
    return out


def match_sets(found, expected, what):
    """Every expected colour found and nothing else large; within a small tolerance."""
    missing = [e for e in expected if not any(near(e, f) for f in found)]
    extra = [f for f in found if not any(near(e, f) for e in expected)]
    if missing or extra:
        fail("%s: colours on screen %s, legend %s (missing %s, unexpected %s)"
             % (what, sorted(found), sorted(expected), missing, extra))


def transeg(binary, *args):
    proc = subprocess.run([binary] + list(args), capture_output=True, text=True)
    if proc.returncode != 0:
        fail("transeg %s exited %d:\n%s" % (" ".join(args), proc.returncode, proc.stderr))
    return proc.stdout


def check_no_external_refs(page):
    text = open(page, encoding="utf-8").read()
    for pattern in (r"https?://", r"<script[^>]*\bsrc=", r"<link\b", r"@import"):
        m = re.search(pattern, text)
        if m:
            fail("%s: external reference %r at offset %d" % (page, m.group(0), m.start()))


# ---------------------------------------------------------------- checks

def check_view(chromium, binary, work):
    """A 24 x 24 grid plane: 6 strips with segment ids 3..8, and 3 labels in thirds."""
    n = 24
    off = os.path.join(work, "plane.off")
    with open(off, "w") as f:
        f.write("OFF\n%d %d 0\n" % ((n + 1) ** 2, 2 * n * n))
        for j in range(n + 1):
            for i in range(n + 1):
                f.write("%g %g 0\n" % (i / n - 0.5, j / n - 0.5))
        faces = []
        for j in range(n):
            for i in range(n):
                v = j * (n + 1) + i
                faces += [(v, v + 1, v + n + 2), (v, v + n + 2, v + n + 1)]
        for a, b, c in faces:
            f.write("3 %d %d %d\n" % (a, b, c))
    strip = [3 + (k // 2 % n) * 6 // n for k in range(2 * n * n)]
    seg = os.path.join(work, "strips.seg")
    with open(seg, "w") as f:
        f.write("".join("%d\n" % s for s in strip))
    # Labels by rows of the grid: faces 2*n*j .. of row j; thirds of the rows.
    labels = os.path.join(work, "thirds_labels.txt")
    names = ["alpha", "beta", "gamma"]
    with open(labels, "w") as f:
        for li, name in enumerate(names):
            ids = [k + 1 for k in range(2 * n * n) if (k // (2 * n)) * 3 // n == li]
            f.write("%s\n%s\n" % (name, " ".join(map(str, ids))))
    page = os.path.join(work, "plane.html")
    transeg(binary, "view", off, seg, labels, "-o", page, "--title", "plane")
    check_no_external_refs(page)
    png = os.path.join(work, "plane.png")
    dom, log = run_page(chromium, page, png, (1100, 620),
                        "#shading=unlit&boundaries=0&antialias=0&legend=0&camera=0,0,1")
    check_status_and_log(dom, log, "view page")
    legend = legend_colours(dom)
    if len(legend) != 9:
        fail("view page: %d legend colours, expected 6 segments + 3 labels" % len(legend))
    width, height, rows = read_png(png)
    found = large_colours(colour_counts(rows), 200)
    match_sets(found, legend, "view page")
    print("view page: %d colours on screen = 6 segments + 3 labels of the legend" % len(found))


def check_report(chromium, binary, work):
    import json
    cats = ["Airplane", "Chair", "Cup"]
    def result(algorithm, base, per_model=False):
        doc = {"algorithm": algorithm, "layout": "psb",
               "overall": {"cd": base, "hd": base * 1.5, "ri": base * 2},
               "categories": {c: {"cd": base + 0.01 * i, "hd": base * 1.5 + 0.01 * i,
                                  "ri": base * 2 + 0.02 * i, "models": 2}
                              for i, c in enumerate(cats)},
               "models": 6, "failed": 0}
        if per_model:
            doc["per_model"] = [{"name": str(61 + i), "category": cats[i % 3], "faces": 1000 + i,
                                 "cd": base, "hd": base, "ri": base * (1 + i / 10)}
                                for i in range(6)]
        return doc
    analysis = lambda algorithm, shift: {
        "command": "analyze", "algorithm": algorithm, "source": "psb-full.tar.xz",
        "properties": [{"key": "segments_per_model", "title": "Segments per model",
                        "x_label": "segments", "bin_edges": [0, 2, 4, 6, 8, 10],
                        "overall": [0.1, 0.3 + shift, 0.3 - shift, 0.2, 0.1],
                        "categories": {c: [0.2, 0.2, 0.2, 0.2, 0.2] for c in cats}}]}
    files = []
    for name, doc in (("transeg.json", result("transeg", 0.10, True)),
                      ("human.json", result("human", 0.08)),
                      ("none.json", result("none", 0.30)),
                      ("analyze-human.json", analysis("human", 0.0)),
                      ("analyze-transeg.json", analysis("transeg", 0.1))):
        path = os.path.join(work, name)
        with open(path, "w") as f:
            json.dump(doc, f)
        files.append(path)
    page = os.path.join(work, "report.html")
    svg_dir = os.path.join(work, "svg")
    transeg(binary, "report", *files, "-o", page, "--svg-dir", svg_dir)
    check_no_external_refs(page)
    svgs = sorted(os.listdir(svg_dir))
    # 3 metrics x (ranking + categories) + 1 property x (overall + 3 categories)
    if len(svgs) != 10:
        fail("report: %d SVG files, expected 10: %s" % (len(svgs), svgs))
    png = os.path.join(work, "report.png")
    dom, log = run_page(chromium, page, png, (1200, 1600), webgl=False)
    check_status_and_log(dom, log, "report page")
    if dom.count("<svg") != 10:
        fail("report page: %d charts in the DOM, expected 10" % dom.count("<svg"))
    width, height, rows = read_png(png)
    counts = colour_counts(rows)
    series = [hex_rgb(h) for h in ("#4e79a7", "#f28e2b", "#e15759")]
    for i, colour in enumerate(series):
        n = sum(c for px, c in counts.items() if near(px, colour, 2))
        if n < 500:
            fail("report page: series %d colour %s covers only %d pixels" % (i, colour, n))
    coloured = sum(n for c, n in counts.items() if max(c) - min(c) > 40)
    print("report page: 10 charts, %d coloured pixels" % coloured)


def extract_psb(work, data_dir):
    """PSB model 381 and its first human segmentation from ../shared/data's psb-mini."""
    archive = os.path.join(data_dir, "psb-mini.tar.xz")
    if not os.path.exists(archive):
        print("SKIP: %s is absent (the PSB data lives in ../shared/data)" % archive)
        sys.exit(SKIP)
    off_member = "MeshsegBenchmark-mini/data/off/381.off"
    seg_member = "MeshsegBenchmark-mini/data/seg/Benchmark/381/381_0.seg"
    subprocess.run(["tar", "-xJf", archive, "-C", work, off_member, seg_member], check=True)
    return os.path.join(work, off_member), os.path.join(work, seg_member)


def check_mesh(chromium, binary, work, off, seg):
    """A mesh and a segmentation, seen from the front and the back."""
    page = os.path.join(work, "mesh.html")
    transeg(binary, "view", off, seg, "-o", page)
    check_no_external_refs(page)
    ids = [int(x) for x in open(seg).read().split()]
    sizes = {}
    for s in ids:
        sizes[s] = sizes.get(s, 0) + 1
    seen = set()
    legend = None
    for k, camera in enumerate(("0.6,0.5,1", "-0.6,-0.5,-1")):
        png = os.path.join(work, "mesh-%d.png" % k)
        dom, log = run_page(chromium, page, png, (900, 900),
                            "#shading=unlit&boundaries=0&antialias=0&legend=0&camera=" + camera)
        check_status_and_log(dom, log, "view page")
        legend = legend_colours(dom)
        _, _, rows = read_png(png)
        seen |= set(large_colours(colour_counts(rows), 20))
    if len(legend) != len(sizes):
        fail("view page: %d legend colours for %d segments" % (len(legend), len(sizes)))
    extra = [c for c in seen if not any(near(c, e) for e in legend)]
    if extra:
        fail("view page: colours not in the legend: %s" % extra)
    on_screen = sum(1 for e in legend if any(near(c, e) for c in seen))
    # Every segment of at least 2% of the faces must show from one of the two sides.
    big = sum(1 for n in sizes.values() if n >= 0.02 * len(ids))
    if on_screen < big:
        fail("view page: %d of %d segments on screen, %d are large" % (on_screen, len(sizes),
                                                                            big))
    print("view page: %d segments, %d colours on screen (front and back)" % (len(sizes),
                                                                                 on_screen))


def main():
    if len(sys.argv) < 4 or sys.argv[1] not in ("view", "report", "psb", "mesh"):
        print(__doc__)
        return 2
    chromium = find_chromium()
    if not chromium:
        print("SKIP: chromium is not installed (scripts/install-deps.sh installs it)")
        return SKIP
    mode, binary, work = sys.argv[1], sys.argv[2], sys.argv[3]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    if mode == "view":
        check_view(chromium, binary, work)
    elif mode == "report":
        check_report(chromium, binary, work)
    elif mode == "psb":
        check_mesh(chromium, binary, work, *extract_psb(work, sys.argv[4]))
    else:
        check_mesh(chromium, binary, work, os.path.abspath(sys.argv[4]),
                   os.path.abspath(sys.argv[5]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
