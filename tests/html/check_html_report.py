#!/usr/bin/env python3
"""Opens a bondlab HTML report in headless Chromium, as a user meets it, and checks what it shows.

    check_html_report.py --bondlab EXE --chromium EXE --work DIR diagnose DATA.csv [--expect-effects A,B]
    check_html_report.py --bondlab EXE --chromium EXE --work DIR campaign SOURCE_DIR
    check_html_report.py --bondlab EXE --chromium EXE --work DIR specimen SOURCE_DIR
    check_html_report.py --bondlab EXE --chromium EXE --work DIR specimen-diagnosis SOURCE_DIR

The report is made by bondlab itself (`diagnose --html`, `campaign --html`, `calibrate --triaxial
--html`, `diagnose --triaxial --html`), then loaded by
Chromium (--dump-dom: the DOM after the page's script ran; --print-to-pdf: the printed pages).
Checked: no script error reached the console, the page's script ran to its end (data-ready), nothing
is fetched from the network, and the elements a reader looks for are there and agree with bondlab's
JSON outputs and with what the inputs say (one plot per test of the CSV, one panel per sigma3 of the
campaign file, the paper's six trends, the fit's report.json and rmse_segments.csv, the specimen diagnosis's
report.json). Exit 0 when every check holds, 1 with the failed checks.
Chromium missing is a failure, not a skip: scripts/setup.sh installs it.
"""
import argparse
import csv
import html.parser
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

FAILURES = []


def check(condition, what):
    if not condition:
        FAILURES.append(what)
    return condition


class Dom(html.parser.HTMLParser):
    """The elements of a page: (tag, attributes, text directly inside), in document order."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.elements = []
        self.stack = []

    def handle_starttag(self, tag, attrs):
        element = {"tag": tag, "attrs": dict(attrs), "text": ""}
        element["own_classes"] = (element["attrs"].get("class") or "").split()
        element["ancestry"] = [id(e) for e in self.stack]
        self.elements.append(element)
        if tag not in ("meta", "br", "img", "input", "link", "circle", "line", "rect", "polyline", "polygon"):
            self.stack.append(element)

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if self.stack and self.stack[-1]["tag"] == tag:
            self.stack.pop()

    def handle_endtag(self, tag):
        for k in range(len(self.stack) - 1, -1, -1):
            if self.stack[k]["tag"] == tag:
                del self.stack[k:]
                break

    def handle_data(self, data):
        for element in self.stack:
            element["text"] += data

    def find(self, tag=None, cls=None, element_id=None):
        return [e for e in self.elements
                if (tag is None or e["tag"] == tag) and (cls is None or cls in e["own_classes"])
                and (element_id is None or e["attrs"].get("id") == element_id)]

    def inside(self, outer, tag=None, cls=None):
        return [e for e in self.elements if id(outer) in e["ancestry"]
                and (tag is None or e["tag"] == tag) and (cls is None or cls in e["own_classes"])]


def run(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, timeout=600, **kwargs)
    return result.returncode, result.stdout, result.stderr


def chromium_open(chromium, page, work):
    """The rendered DOM, the console's errors and the printed PDF of `page`."""
    profile = tempfile.mkdtemp(prefix="chromium-profile.", dir=work)
    common = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
              "--disable-extensions", "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0"]
    url = "file://" + os.path.abspath(page)
    code, dom, log = run(common + ["--dump-dom", url])
    check(code == 0, f"chromium --dump-dom exited {code}: {log[-2000:]}")
    console = [line for line in log.splitlines() if "CONSOLE" in line]
    pdf = os.path.join(work, "printed.pdf")
    code, _, plog = run(common + ["--no-pdf-header-footer", "--print-to-pdf=" + pdf, url])
    check(code == 0 and os.path.exists(pdf), f"chromium --print-to-pdf exited {code}: {plog[-2000:]}")
    shutil.rmtree(profile, ignore_errors=True)
    return dom, console, pdf


def check_page_basics(page, dom_text, console, pdf):
    """What every report must do: render without a script error, offline, and print."""
    for line in console:
        check(not re.search(r"Uncaught|Error|error", line), "console error: " + line)
    check(re.search(r"<html[^>]*data-ready=\"1\"", dom_text) is not None,
          "the page's script did not run to its end (no data-ready on <html>)")
    check("script-error" not in dom_text, "a script error was written into the page")
    source = open(page, encoding="utf-8").read()
    # Offline: the only URL is the SVG namespace; no element loads anything.
    urls = set(re.findall(r"(?:https?:)?//[A-Za-z0-9.-]+\.[a-z]{2,}[^\s\"'<>)]*", source))
    check(urls <= {"http://www.w3.org/2000/svg"}, f"the page refers to the network: {sorted(urls)}")
    check(re.search(r"<(img|link|iframe|object|embed)\b|<script[^>]*\bsrc=", source) is None,
          "the page loads an external resource")
    if os.path.exists(pdf):
        data = open(pdf, "rb").read()
        pages = len(re.findall(rb"/Type\s*/Page[^s]", data))
        check(data.startswith(b"%PDF") and pages >= 1, f"the printed report is not a PDF with pages ({pages})")


def table_rows(dom, table_id):
    tables = dom.find("table", element_id=table_id)
    if not check(len(tables) == 1, f"one table #{table_id} (found {len(tables)})"):
        return []
    body = dom.inside(tables[0], "tbody")
    rows = dom.inside(body[0], "tr") if body else []
    return [(row, [c["text"].strip() for c in dom.inside(row, "td")]) for row in rows]


def refuses_unwritable(args, command, option, present=()):
    """A report into a directory that cannot be written: exit 2 naming the option, before any work,
    and nothing written."""
    blocker = os.path.join(args.work, "a_file")
    open(blocker, "w").close()
    for target in (os.path.join(args.work, "missing_dir", "r.html"), os.path.join(blocker, "r.html"),
                   args.work):
        code, _, err = run([args.bondlab] + command + [option, target])
        check(code == 2 and option in err, f"{option} {target}: exit {code} (expected 2 naming {option}): {err[-300:]}")
    written = sorted(set(os.listdir(args.work)) - {"a_file", *present})
    check(not written, f"nothing written: {written}")
    os.remove(blocker)


def diagnose(args):
    data = args.target[0]
    refuses_unwritable(args, ["diagnose", data], "--html")
    page = os.path.join(args.work, "diagnosis.html")
    report = os.path.join(args.work, "diagnosis.json")
    code, out, err = run([args.bondlab, "diagnose", data, "--html", page, "--json", report])
    if not check(code == 0, f"bondlab diagnose exited {code}: {err[-2000:]}"):
        return
    d = json.load(open(report))
    dom_text, console, pdf = chromium_open(args.chromium, page, args.work)
    check_page_basics(page, dom_text, console, pdf)
    dom = Dom()
    dom.feed(dom_text)

    verdict = dom.find(element_id="verdict")
    if check(len(verdict) == 1, "one #verdict element"):
        shown = " ".join(verdict[0]["text"].split())
        check(shown == " ".join(d["verdict"]["text"].split()), f"verdict shown '{shown[:200]}' is bondlab's")
        check(("Verdict:" in out) and shown[:40] in " ".join(out.split()), "the printed verdict is the page's")

    # One plot per test of the CSV (outlier tests, named by bondlab, left out).
    with open(data, newline="") as f:
        tests = {row["test_id"] for row in csv.DictReader(r for r in f if not r.startswith("#"))}
    outliers = set(d["verdict"]["outlier_tests"])
    plots = dom.find("svg", cls="test-curve")
    check(len(plots) == len(tests - outliers), f"{len(tests - outliers)} test plots (found {len(plots)})")
    shown_ids = {e["attrs"].get("data-test") for e in dom.find("figure", cls="test")}
    check(shown_ids == tests - outliers, f"the plots are the CSV's tests: {sorted(shown_ids ^ (tests - outliers))}")
    for svg in plots[:3]:
        check(len(dom.inside(svg, "circle")) > 10, "measured samples drawn as points")
        check(len(dom.inside(svg, "g", "model-base")) == 1, "the base law's curve in each plot")

    # Flagged segments: as many coloured marks as bondlab flags, coloured darker for a larger misfit.
    flagged = [s for s in d["segments"] if s["systematic"]]
    rows = table_rows(dom, "segments")
    check(len(rows) == len(d["segments"]), f"every segment in the table ({len(rows)} of {len(d['segments'])})")
    flagged_rows = [r for r, _ in rows if "flagged" in r["own_classes"]]
    check(len(flagged_rows) == len(flagged), f"{len(flagged)} flagged rows (found {len(flagged_rows)})")
    marks = dom.find("g", cls="flagged-segment")
    expected_marks = sum(s["tests"] for s in flagged)
    check(len(marks) == expected_marks, f"{expected_marks} flagged marks in the plots (found {len(marks)})")
    colours = []
    for row, cells in rows:
        swatch = [e for e in dom.inside(row, "span", "swatch")]
        if swatch:
            rgb = re.search(r"#([0-9a-f]{6})", swatch[0]["attrs"].get("style", ""))
            colours.append((float(cells[5]), int(rgb.group(1)[2:4], 16)) if rgb else (float(cells[5]), None))
    check(all(g is not None for _, g in colours), "every flagged row has a colour")
    ordered = sorted((m, g) for m, g in colours if g is not None)
    check(all(a[1] >= b[1] for a, b in zip(ordered, ordered[1:])),
          f"a larger misfit is coloured darker (green channel falls): {ordered}")

    # The ranking: every candidate of the first step, the selected effects marked as bondlab chose.
    rows = table_rows(dom, "ranking")
    check(len(rows) == len(d["candidates"]), f"{len(d['candidates'])} ranked candidates (found {len(rows)})")
    check([c[1] for _, c in rows] == [c["effect"] for c in d["candidates"]], "the ranking is bondlab's order")
    selected = [c[1] for step in range(len(d["steps"]))
                for _, c in table_rows(dom, "ranking" if step == 0 else f"ranking-step-{step + 1}")
                if c[-1] == "selected"]
    check(selected == d["verdict"]["missing_effects"], f"selected {selected} = {d['verdict']['missing_effects']}")
    if args.expect_effects is not None:
        expected = [e for e in args.expect_effects.split(",") if e]
        check(set(expected) <= set(selected), f"the generator's effects {expected} are selected ({selected})")
        if not expected:
            check(not selected, f"no effect is selected on data of the base law ({selected})")

    # Before and after: the overall rmse as bondlab's JSON has it.
    rows = table_rows(dom, "before-after")
    if check(len(rows) == 2, "base and final rows in #before-after"):
        check(abs(float(rows[0][1][1]) - d["base"]["rmse_N"]) <= 5e-4 * d["base"]["rmse_N"], "base rmse shown")
        check(abs(float(rows[1][1][1]) - d["final"]["rmse_N"]) <= 5e-4 * d["final"]["rmse_N"], "final rmse shown")
    check(len(table_rows(dom, "parameters")) > 0, "the calibrated parameters with intervals")


CAMPAIGN = """format = "bondlab-campaign/1"
[sample]
config = "{source}/data/dem/paper.toml"
set = ["sample.n_discs=200", "sample.width=0.08", "preparation.layers=2"]
seeds = [3]
[run]
set = ["biaxial.max_axial_strain=0.01"]
[[axis]]
key = "rtb"
values = ["0kN", "1kN"]
[[axis]]
key = "sigma3"
values = ["50kPa", "100kPa"]
"""


def campaign(args):
    source = args.target[0]
    config = os.path.join(args.work, "small.toml")
    with open(config, "w") as f:
        f.write(CAMPAIGN.format(source=source))
    refuses_unwritable(args, ["campaign", "--config", config, "--out", os.path.join(args.work, "refused")], "--html",
                       present=["small.toml"])
    page = os.path.join(args.work, "campaign.html")
    out = os.path.join(args.work, "out")
    code, _, err = run([args.bondlab, "campaign", "--config", config, "--out", out, "--no-plots", "--no-progress",
                        "--threads-per-run", "1", "--html", page])
    if not check(code == 0, f"bondlab campaign exited {code}: {err[-2000:]}"):
        return
    trends = json.load(open(os.path.join(out, "trends.json")))["trends"]
    with open(os.path.join(out, "campaign.csv"), newline="") as f:
        runs = list(csv.DictReader(f))
    dom_text, console, pdf = chromium_open(args.chromium, page, args.work)
    check_page_basics(page, dom_text, console, pdf)
    dom = Dom()
    dom.feed(dom_text)
    # The campaign file has two sigma3 values and two bond strengths: a panel per sigma3, a line per
    # bond strength in each.
    for cls in ("campaign-q", "campaign-volumetric"):
        panels = dom.find("svg", cls=cls)
        check(len(panels) == 2, f"two {cls} panels (found {len(panels)})")
        for svg in panels:
            check(len(dom.inside(svg, "g", "run")) == 2, f"two runs per {cls} panel")
            check(len(dom.inside(svg, "polyline")) >= 2, f"their curves are drawn in {cls}")
    envelopes = dom.find("svg", cls="envelope")
    check(len(envelopes) == 2, f"peak and residual envelope plots (found {len(envelopes)})")
    rows = table_rows(dom, "runs")
    check(len(rows) == 4 and all(c[-1] == "done" for _, c in rows), f"four runs, done ({[c[-1] for _, c in rows]})")
    for (_, cells), run_row in zip(rows, runs):
        peak = float(run_row["peak_q_Pa"]) / 1e3
        check(abs(float(cells[1]) - peak) <= 1e-3 * peak, f"peak q of {cells[0]}: {cells[1]} kPa vs {peak}")
    # The paper's six findings (Section 3.3), each with PASS, FAIL or n/a as trends.json decides.
    rows = table_rows(dom, "trends")
    check(len(rows) == 6, f"the paper's six trends (found {len(rows)})")
    for (_, cells), t in zip(rows, trends):
        expected = "n/a" if t["pass"] is None else ("PASS" if t["pass"] else "FAIL")
        check(cells[0] == t["id"] and cells[1] == expected, f"trend {cells[:2]} is {t['id']} {expected}")
    check(any(t["pass"] is not None for t in trends), "the campaign decides some of the trends")
    rows = table_rows(dom, "envelopes")
    check(len(rows) == 4, f"peak and residual envelopes of the two bond strengths (found {len(rows)})")

SPECIMENS = """format = "bondlab-campaign/1"
[sample]
config = "{source}/data/dem/paper.toml"
set = ["sample.n_discs=100", "sample.width=0.06", "preparation.layers=2"]
seeds = [1, 2]
[run]
rtb = "1kN"
set = ["biaxial.max_axial_strain=0.01"]
"""


def tiny_specimen_curves(args, sigma3_and_settings):
    """SPECIMENS in the work directory and curves of a hidden specimen (seed 101, 25 points) made with
    `synth --kind triaxial --sigma3 ...`; (config, measured), measured None when synth failed."""
    config = os.path.join(args.work, "specimens.toml")
    with open(config, "w") as f:
        f.write(SPECIMENS.format(source=args.target[0]))
    measured = os.path.join(args.work, "measured.csv")
    code, _, err = run([args.bondlab, "synth", "--kind", "triaxial", "--campaign", config, "--sigma3"] +
                       sigma3_and_settings + ["--seed", "101", "--points", "25", "--jobs", "2", "--out", measured])
    if not check(code == 0, f"bondlab synth --kind triaxial exited {code}: {err[-2000:]}"):
        return config, None
    return config, measured


def specimen(args):
    """A tiny fit (100 discs, 1 % strain, two sigma3, one free parameter, generation 0 and 1) and its page."""
    config, measured = tiny_specimen_curves(args, ["50kPa", "100kPa", "--set", "rtb=0.7kN", "--noise-q", "0.5kPa"])
    if measured is None:
        return
    present = sorted(os.listdir(args.work))
    fit = ["calibrate", "--triaxial", measured, "--campaign", config, "--free", "rtb=0.3kN:2kN",
           "--generations", "1", "--population", "5", "--seed", "1", "--jobs", "2", "--threads-per-run", "1",
           "--no-progress", "--no-plots"]
    refuses_unwritable(args, fit + ["--out", os.path.join(args.work, "refused")], "--html", present=present)
    page = os.path.join(args.work, "fit.html")
    out = os.path.join(args.work, "fit")
    code, stdout, err = run([args.bondlab] + fit + ["--out", out, "--html", page])
    if not check(code == 0, f"bondlab calibrate --triaxial exited {code}: {err[-2000:]}"):
        return
    check(page in stdout, "calibrate says where the page was written")
    report = json.load(open(os.path.join(out, "report.json")))
    with open(os.path.join(out, "rmse_segments.csv"), newline="") as f:
        segments = list(csv.DictReader(f))
    with open(os.path.join(out, "history.csv"), newline="") as f:
        history = list(csv.DictReader(f))
    dom_text, console, pdf = chromium_open(args.chromium, page, args.work)
    check_page_basics(page, dom_text, console, pdf)
    dom = Dom()
    dom.feed(dom_text)

    summary = dom.find(element_id="summary")
    if check(len(summary) == 1, "one #summary element"):
        shown = float(summary[0]["attrs"]["data-start"]), float(summary[0]["attrs"]["data-fitted"])
        wanted = report["objective"]["start"], report["objective"]["fitted"]
        check(all(abs(a - b) <= 1e-6 * abs(b) for a, b in zip(shown, wanted)), f"objective {shown} is {wanted}")
    # The fitted value and its 95 % interval as report.json has them.
    rows = table_rows(dom, "parameters")
    if check(len(rows) == 1 and rows[0][1][0] == "rtb", f"one fitted parameter, rtb ({[c[0] for _, c in rows]})"):
        p = report["parameters"]["rtb"]
        cells = rows[0][1]
        for shown, wanted, what in ((float(cells[1].split()[0]), p["estimate"], "estimate"),
                                    (float(cells[2]), p["ci95"][0], "95 % low"),
                                    (float(cells[3]), p["ci95"][1], "95 % high")):
            check(abs(shown - wanted) <= 1e-4 * abs(wanted), f"rtb {what}: {shown} vs {wanted}")
    kind = dom.find(element_id="interval-kind")
    check(len(kind) == 1 and kind[0]["attrs"].get("data-confidence") ==
          ("1" if report["parameters"]["rtb"]["ci95_is_confidence_interval"] else "0"),
          "the page says whether the range is a confidence interval, as report.json does")

    # Per sigma3 a q and an eps_v plot with the measured, start and fitted curves, and under each a
    # strip of misfit segments (start and fitted) with the z of rmse_segments.csv.
    sigma3 = sorted({float(r["sigma3_Pa"]) for r in segments})
    check(len(sigma3) == 2, f"two sigma3 in rmse_segments.csv ({sigma3})")
    for cls in ("specimen-q", "specimen-volumetric"):
        panels = dom.find("svg", cls=cls)
        check(len(panels) == len(sigma3), f"{len(sigma3)} {cls} panels (found {len(panels)})")
        for svg in panels:
            for series in ("measured", "model-start", "model-fitted"):
                check(len(dom.inside(svg, "g", series)) == 1, f"{series} in each {cls} panel")
            check(len(dom.inside(svg, "circle")) >= 20, f"the measured points drawn in {cls}")
    z_wanted = {}
    for r in segments:
        if r["segment"] == "all":
            continue
        for quantity, column in (("q", "z2_q"), ("volumetric", "z2_volumetric_strain")):
            value = float(r[column]) if r[column] else float("nan")
            z_wanted[(r["point"], float(r["sigma3_Pa"]), quantity, r["segment"])] = value ** 0.5
    strips = dom.find("svg", cls="misfit-strip")
    check(len(strips) == 2 * len(sigma3), f"{2 * len(sigma3)} misfit strips (found {len(strips)})")
    seen, colours = set(), []
    for strip in strips:
        s3, quantity = float(strip["attrs"]["data-sigma3"]), strip["attrs"]["data-quantity"]
        for g in dom.inside(strip, "g", "misfit-segment"):
            key = (g["attrs"]["data-point"], s3, quantity, g["attrs"]["data-segment"])
            seen.add(key)
            shown = float(g["attrs"]["data-z"])
            wanted = z_wanted.get(key)
            check(wanted is not None and abs(shown - wanted) <= 1e-4 * max(wanted, 1e-9),
                  f"misfit of {key}: z {shown} is sqrt(z2) of rmse_segments.csv ({wanted})")
            fill = [e["attrs"].get("fill", "") for e in dom.inside(g, "rect")]
            if fill and re.match(r"#[0-9a-f]{6}$", fill[0]):
                colours.append((shown, fill[0]))
    check(seen == set(z_wanted), f"every segment of rmse_segments.csv in the strips: {sorted(seen ^ set(z_wanted))}")
    within = {c for z, c in colours if z <= 1.0}
    beyond = sorted((z, int(c[3:5], 16)) for z, c in colours if z > 1.0)
    check(len(within) <= 1, f"one colour for the segments within the noise ({within})")
    check(all(a[1] >= b[1] for a, b in zip(beyond, beyond[1:])),
          f"a larger misfit is coloured darker (green channel falls): {beyond}")
    check(len({c for _, c in colours}) >= 2, "the segments' colours differ with their misfit")

    # rmse per segment before and after, as rmse_segments.csv has them.
    rows = table_rows(dom, "segments")
    start_rows = [r for r in segments if r["point"] == "start"]
    fitted_rows = {(r["sigma3_Pa"], r["segment"]): r for r in segments if r["point"] == "fitted"}
    check(len(rows) == len(start_rows), f"every segment in #segments ({len(rows)} of {len(start_rows)})")
    for (_, cells), r in zip(rows, start_rows):
        f = fitted_rows[(r["sigma3_Pa"], r["segment"])]
        for shown, wanted, what in ((cells[3], float(r["rmse_q_Pa"]) / 1e3, "rmse q start"),
                                    (cells[4], float(f["rmse_q_Pa"]) / 1e3, "rmse q fitted"),
                                    (cells[5], 100 * float(r["rmse_volumetric_strain"]), "rmse eps_v start"),
                                    (cells[6], 100 * float(f["rmse_volumetric_strain"]), "rmse eps_v fitted")):
            check(abs(float(shown) - wanted) <= 1e-3 * abs(wanted) + 1e-12,
                  f"{what} at {r['sigma3_Pa']} {r['segment']}: {shown} vs {wanted}")

    # The history: a row per generation with its best objective, as history.csv has them.
    best = {}
    for r in history:
        if r["status"] == "done":
            g = int(r["generation"])
            best[g] = min(best.get(g, float("inf")), float(r["objective"]))
    rows = table_rows(dom, "generations")
    check(len(rows) == 2 and len(best) == 2, f"generations 0 and 1 ({len(rows)} rows, history {sorted(best)})")
    for _, cells in rows:
        g = int(cells[0])
        check(abs(float(cells[3]) - best[g]) <= 1e-4 * best[g], f"best objective of generation {g}: {cells[3]}")
    plots = dom.find("svg", cls="history")
    done = sum(r["status"] == "done" for r in history)
    marks = [c for g in (dom.inside(plots[0], "g", "candidate") if plots else []) for c in dom.inside(g, "circle")]
    check(len(plots) == 1 and len(marks) == done, f"the history plot shows every candidate run ({len(marks)} of {done})")


def specimen_diagnosis(args):
    """A tiny specimen diagnosis (100 discs, 1 % strain, two sigma3, R_tb free, bond_rolling the one
    candidate, generation 0 of each fit) and its page, checked against its report.json."""
    config, measured = tiny_specimen_curves(args, ["50kPa", "150kPa", "--set", "rtb=0.7kN", "--effect",
                                                   "bond_rolling.k_r=8000"])
    if measured is None:
        return
    present = sorted(os.listdir(args.work))
    command = ["diagnose", "--triaxial", measured, "--campaign", config, "--free", "rtb=0.3kN:2kN",
               "--effects", "bond_rolling", "--candidate-range", "effects.bond_rolling.k_r=0:8000",
               "--generations", "0", "--candidate-generations", "0", "--population", "5", "--seed", "1",
               "--jobs", "2", "--threads-per-run", "1", "--no-progress"]
    refuses_unwritable(args, command + ["--out", os.path.join(args.work, "refused")], "--html", present=present)
    page = os.path.join(args.work, "diagnosis.html")
    out = os.path.join(args.work, "diagnosis")
    code, stdout, err = run([args.bondlab] + command + ["--out", out, "--html", page])
    if not check(code == 0, f"bondlab diagnose --triaxial exited {code}: {err[-2000:]}"):
        return
    check(page in stdout, "diagnose says where the page was written")
    report = json.load(open(os.path.join(out, "report.json")))
    dom_text, console, pdf = chromium_open(args.chromium, page, args.work)
    check_page_basics(page, dom_text, console, pdf)
    dom = Dom()
    dom.feed(dom_text)

    # The verdict as report.json says it: the effects named, the text, the objectives before and after.
    missing = report["verdict"]["missing_effects"]
    verdict = dom.find(element_id="verdict")
    if check(len(verdict) == 1, "one #verdict element"):
        attrs = verdict[0]["attrs"]
        check(attrs.get("data-missing", "") == ",".join(missing) or attrs.get("data-missing", "") == ", ".join(missing),
              f"the page names the effects report.json names: {attrs.get('data-missing')} vs {missing}")
        check(" ".join(verdict[0]["text"].split()) == " ".join(report["verdict"]["text"].split()),
              "the verdict's text is report.json's")
        for key, wanted in (("data-base", report["base"]["objective"]), ("data-final", report["final"]["objective"])):
            shown = float(attrs.get(key, "nan"))
            check(abs(shown - wanted) <= 1e-6 * abs(wanted), f"{key} {shown} is {wanted}")

    # Per sigma3 a q and an eps_v plot: the measured points, the base law's curve and, when an effect is
    # named, the final model's; under each a strip with the z of report.json's segments.
    models = [("base", report["base"])] + ([("final", report["final"])] if missing else [])
    sigma3 = sorted({s["sigma3_Pa"] for s in report["base"]["segments"]})
    check(len(sigma3) == 2, f"two sigma3 in report.json ({sigma3})")
    for cls in ("specimen-q", "specimen-volumetric"):
        panels = dom.find("svg", cls=cls)
        check(len(panels) == len(sigma3), f"{len(sigma3)} {cls} panels (found {len(panels)})")
        for svg in panels:
            check(len(dom.inside(svg, "g", "measured")) == 1, f"the measured curve in each {cls} panel")
            check(len(dom.inside(svg, "g", "model-base")) == 1, f"the base law's curve in each {cls} panel")
            check(len(dom.inside(svg, "g", "model-final")) == (1 if missing else 0),
                  f"the final model's curve in each {cls} panel exactly when an effect is named")
    z_wanted = {}
    for name, model in models:
        for s in model["segments"]:
            if s["segment"] == "all":
                continue
            for quantity, key in (("q", "z2_q"), ("volumetric", "z2_volumetric_strain")):
                z2 = s[key]
                z_wanted[(name, float(s["sigma3_Pa"]), quantity, s["segment"])] = \
                    z2 ** 0.5 if z2 is not None and z2 >= 0 else float("nan")
    seen = set()
    for strip in dom.find("svg", cls="misfit-strip"):
        s3, quantity = float(strip["attrs"]["data-sigma3"]), strip["attrs"]["data-quantity"]
        for g in dom.inside(strip, "g", "misfit-segment"):
            key = (g["attrs"]["data-point"], s3, quantity, g["attrs"]["data-segment"])
            seen.add(key)
            shown, wanted = float(g["attrs"]["data-z"]), z_wanted.get(key)
            check(wanted is not None and (shown == wanted or abs(shown - wanted) <= 1e-4 * max(wanted, 1e-9)),
                  f"misfit of {key}: z {shown} is sqrt(z2) of report.json ({wanted})")
    check(seen == set(z_wanted), f"every segment of report.json in the strips: {sorted(seen ^ set(z_wanted))}")

    # Where the base law fails beyond the scatter, as report.json lists it.
    beyond = dom.find("div", element_id="beyond-base")
    if check(len(beyond) == 1, "one #beyond-base"):
        items = dom.inside(beyond[0], "li")
        check(len(items) == len(report["base"]["beyond_scatter"]),
              f"{len(report['base']['beyond_scatter'])} failures of the base law listed (found {len(items)})")

    # The candidates: a row per fit, with report.json's effect, delta BIC and selection.
    rows = table_rows(dom, "candidates")
    check(len(rows) == len(report["candidates"]), f"a row per candidate fit ({len(rows)} of {len(report['candidates'])})")
    for (row, cells), c in zip(rows, report["candidates"]):
        check(cells[1] == c["effect"], f"candidate {cells[1]} is {c['effect']}")
        check(abs(float(cells[6]) - c["delta_bic"]) <= 1e-3 * max(abs(c["delta_bic"]), 1.0),
              f"{c['effect']} delta BIC {cells[6]} is {c['delta_bic']}")
        check((cells[10] == "selected") == c["selected"], f"{c['effect']} selected as report.json says")

    # The features: a row per sigma3 and feature, flagged as report.json flags them.
    rows = table_rows(dom, "features")
    features = report["base"]["features"]
    check(len(rows) == len(features) and len(features) == 8 * len(sigma3),
          f"8 features per sigma3 ({len(rows)} rows, {len(features)} in report.json)")
    for (_, cells), f in zip(rows, features):
        check(cells[1] == f["feature"], f"feature {cells[1]} is {f['feature']}")
        check(cells[4].endswith("*") == f["flagged"], f"{f['feature']} at {f['sigma3_Pa']}: flagged as report.json says")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bondlab", required=True)
    parser.add_argument("--chromium", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--expect-effects")
    parser.add_argument("kind", choices=["diagnose", "campaign", "specimen", "specimen-diagnosis"])
    parser.add_argument("target", nargs=1)
    args = parser.parse_args()
    chromium = shutil.which(args.chromium)
    if chromium is None:
        print(f"FAIL: chromium ('{args.chromium}') not found: install Debian's chromium (scripts/setup.sh)")
        return 1
    args.chromium = chromium
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    {"diagnose": diagnose, "campaign": campaign, "specimen": specimen,
     "specimen-diagnosis": specimen_diagnosis}[args.kind](args)
    for failure in FAILURES:
        print("FAIL:", failure)
    if not FAILURES:
        print(f"OK: the {args.kind} report renders in {chromium} and shows what it should")
        shutil.rmtree(args.work, ignore_errors=True)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
