#!/usr/bin/env python3
"""Browser tests of `flpec report` (issue 26), in Debian's chromium driven by Playwright.

Makes the folders with the `flpec` binary given (closed-loop, 1 s, and air-supply, 10 s, at
their own durations unless --t-end-s shortens them; closed-loop for 10 s at 0.1 ms, the size
bar; one run overlaid on another, a run cut short, a small sweep with Sobol indices, the
injection fit), writes their reports, opens each from file:// with the network refused, and checks:
no console error, no request leaves the page, the plots are drawn (series pixels on every
canvas), a zoom by script on one plot moves every linked plot, a mouse drag does the same,
zoomed in the plot holds every written sample of trace.csv (values equal to the file's), a
click on a cycle row moves the plots to that cycle, and the numbers shown equal
summary.json's (fit.json's for a fit). A screenshot of each is kept in --shots.

    python check_reports.py --flpec target/release/flpec --work /tmp/w --shots target/report-screenshots

Exit status 0 when every check passes, 1 otherwise (each failure is printed).
"""
import argparse
import csv
import json
import math
import shutil
import struct
import subprocess
import sys
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

FAILURES = []


def check(ok, what):
    print(("  ok   " if ok else "  FAIL ") + what, flush=True)
    if not ok:
        FAILURES.append(what)
    return ok


def flpec(binary, *args, status=0):
    t = time.monotonic()
    p = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
    print(f"  $ flpec {' '.join(map(str, args))}  ({time.monotonic() - t:.1f} s, exit {p.returncode})", flush=True)
    if p.returncode != status:
        sys.exit(f"flpec {' '.join(map(str, args))}: exit {p.returncode}, expected {status}\n{p.stderr}")
    return p


def f32(x):
    """x rounded to a 32-bit float, as the report packs the trace's columns."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], [r for r in rows[1:] if len(r) == len(rows[0])]
    return {h: [float(r[k]) if r[k] != "" else math.nan for r in body] for k, h in enumerate(header)}


def lower_bound(t, x):
    lo, hi = 0, len(t)
    while lo < hi:
        m = (lo + hi) // 2
        if t[m] < x:
            lo = m + 1
        else:
            hi = m
    return lo


class Page:
    """One report opened in a fresh page, recording console errors and requests."""

    def __init__(self, browser, html):
        self.url = Path(html).resolve().as_uri()
        self.page = browser.new_page(viewport={"width": 1400, "height": 1000})
        self.errors, self.requests = [], []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url) if r.url != self.url else None)
        # Anything that is not the report itself is refused (and recorded above).
        self.page.route("**/*", lambda route: route.continue_() if route.request.url == self.url else route.abort())
        self.page.goto(self.url)
        self.page.wait_for_function("window.flpecReport && window.flpecReport.ready === true", timeout=60000)

    def js(self, expression, arg=None):
        return self.page.evaluate(expression, arg)

    def settle(self):
        # Linked zooms are applied in a microtask after the one a plot makes; two frames is plenty.
        self.js("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")

    def ranges(self):
        return self.js("() => flpecReport.plots.map((u) => [u.scales.x.min, u.scales.x.max])")

    def common_checks(self, name, shots, min_plots):
        check(not self.errors, f"{name}: no console error {self.errors[:3]}")
        check(not self.requests, f"{name}: no network request {self.requests[:3]}")
        # Series pixels: saturated colour (the grid, axes and text are grey or black).
        counts = self.js(
            """() => [...document.querySelectorAll('.plot canvas, canvas.scatter')].map((c) => {
                 const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
                 let n = 0;
                 for (let i = 0; i < d.length; i += 4) {
                   const mx = Math.max(d[i], d[i+1], d[i+2]), mn = Math.min(d[i], d[i+1], d[i+2]);
                   if (d[i+3] > 0 && mx - mn > 60) n++;
                 }
                 return [c.closest('[id]') ? c.closest('[id]').id : c.id, n];
               })"""
        )
        check(len(counts) >= min_plots, f"{name}: at least {min_plots} plots drawn (found {len(counts)})")
        blank = [i for i, n in counts if n < 200]
        check(not blank, f"{name}: every canvas shows its series (blank: {blank}; pixels {counts})")
        shots.mkdir(parents=True, exist_ok=True)
        self.page.screenshot(path=str(shots / f"{name}.png"), full_page=True)

    def shown_numbers_equal(self, name, truth, selector="td[data-path]"):
        cells = self.js(
            f"""() => [...document.querySelectorAll('{selector}')].map((td) =>
                 [td.dataset.path, Number(td.dataset.run || 0), td.title, td.textContent])"""
        )
        compared, bad = 0, []
        for path, run, title, text in cells:
            text = text.split(" ")[-1]  # the headline prefixes "A " / "B " in an overlay
            value = truth[run]
            for k in [p for p in path.split("/") if p]:
                value = value.get(k) if isinstance(value, dict) else None
            if isinstance(value, bool) or value is None:
                ok = text.strip() in (("true" if value else "false") if isinstance(value, bool) else "\u2013", "")
            elif isinstance(value, (int, float)):
                shown = float(text)
                ok = float(title) == value and math.isclose(shown, value, rel_tol=5e-6, abs_tol=0)
            else:
                ok = text == str(value)
            compared += 1
            if not ok:
                bad.append((path, run, value, title, text))
        check(compared >= 10 and not bad, f"{name}: the {compared} numbers shown equal the file's {bad[:3]}")


def run_report_checks(p, name, run_dirs, shots, overlay=False):
    summaries = [json.loads((d / "summary.json").read_text()) for d in run_dirs]
    trace = read_trace(run_dirs[0] / "trace.csv")
    t = trace["t_s"]
    p.common_checks(name, shots, min_plots=4)
    ids = p.js("() => flpecReport.plotIds")
    check({"pressures", "piston", "flows", "commands"} <= set(ids), f"{name}: the trace groups are plotted ({ids})")
    p.shown_numbers_equal(name, summaries)
    warnings = [w for s in summaries for w in s.get("warnings", [])]
    shown = p.js("() => document.getElementById('warnings').textContent")
    check(all(w in shown for w in warnings), f"{name}: the {len(warnings)} warnings of summary.json are shown")

    full = p.ranges()
    T0, T1 = p.js("() => flpecReport.fullRange")
    check(all(r == [T0, T1] for r in full), f"{name}: every plot starts on the whole run")
    # Zoom one plot by script (as its own drag would): every plot follows.
    t0, t1 = T0 + 0.4 * (T1 - T0), T0 + 0.45 * (T1 - T0)
    p.js("([a, b]) => flpecReport.plots[1].setScale('x', {min: a, max: b})", [t0, t1])
    p.settle()
    r = p.ranges()
    check(all(abs(a - t0) < 1e-12 and abs(b - t1) < 1e-12 for a, b in r),
          f"{name}: a zoom by script on one plot sets every plot's x range ({len(r)} plots)")
    # A mouse drag on the pressures plot.
    p.page.locator("#plot-pressures").scroll_into_view_if_needed()
    box = p.page.locator("#plot-pressures .u-over").bounding_box()
    y = box["y"] + box["height"] / 2
    p.page.mouse.move(box["x"] + 0.2 * box["width"], y)
    p.page.mouse.down()
    p.page.mouse.move(box["x"] + 0.5 * box["width"], y, steps=8)
    p.page.mouse.up()
    p.settle()
    r2 = p.ranges()
    expect = [t0 + 0.2 * (t1 - t0), t0 + 0.5 * (t1 - t0)]
    check(all(abs(a - r2[0][0]) < 1e-12 and abs(b - r2[0][1]) < 1e-12 for a, b in r2)
          and abs(r2[0][0] - expect[0]) < 0.01 * (t1 - t0) and abs(r2[0][1] - expect[1]) < 0.01 * (t1 - t0),
          f"{name}: a mouse drag zooms every plot to the dragged span ({r2[0]} vs {expect})")
    # Zoomed in to ~120 samples: every written sample is drawn, at the file's values.
    i = len(t) // 3
    a, b = t[i], t[min(len(t) - 1, i + 120)]
    p.js("([a, b]) => flpecReport.zoom(a, b)", [a, b])
    p.settle()
    got = p.js("() => { const u = flpecReport.plots[0]; return {t: Array.from(u.data[0]), label: u.series[1].label, y: Array.from(u.data[1])}; }")
    lo, hi = max(0, lower_bound(t, a) - 1), min(len(t), lower_bound(t, b) + 1)
    col = got["label"].split(" (")[0]
    same = (len(got["t"]) == hi - lo and all(x == y for x, y in zip(got["t"], t[lo:hi]))
            and all((math.isnan(v) and w is None) or (w is not None and w == f32(v)) for v, w in zip(trace[col][lo:hi], got["y"])))
    check(overlay or same, f"{name}: zoomed in, the plot holds every sample of trace.csv ({len(got['t'])} drawn, {hi - lo} written; {col} at the file's values)")
    overview = p.js("([a, b]) => { flpecReport.zoom(a, b); return flpecReport.plots[0].data[0].length; }", [T0, T1])
    check(overview <= 4 * 1400, f"{name}: the overview is decimated ({overview} points of {len(t)} samples)")

    cycles = summaries[0].get("cycles", [])
    if check(len(cycles) >= 3, f"{name}: summary.json has cycles ({len(cycles)})"):
        k = len(cycles) // 2
        p.page.locator("#cycles tbody tr").nth(k).click()
        p.settle()
        r3 = p.ranges()
        ts = cycles[k]["t_spark_s"]
        width = r3[0][1] - r3[0][0]
        check(all(x == r3[0] for x in r3) and r3[0][0] < ts < r3[0][1] and width < 0.5 * (T1 - T0),
              f"{name}: clicking cycle row {k} moves every plot to it (spark {ts:.6f} s in {r3[0]})")
        # Sorting: a header click sorts the rows by that column, a second click reverses.
        heads = p.js("() => [...document.querySelectorAll('#cycles thead th')].map((h) => h.textContent)")
        column = heads.index("t_spark_s")
        head = p.page.locator("#cycles thead th").nth(column)
        head.click()
        head.click()
        first = p.js(f"() => document.querySelector('#cycles tbody tr').children[{column}].title")
        check(float(first) == max(c["t_spark_s"] for c in cycles), f"{name}: a header click sorts the cycle table (descending: {first})")
        p.page.locator("#cycles tbody tr").nth(0).click()
        p.settle()
        r4 = p.ranges()
        check(r4[0][0] < cycles[-1]["t_spark_s"] < r4[0][1], f"{name}: after sorting, a row still jumps to its own cycle")
        if shots:
            p.page.locator("#cycles tbody tr").nth(len(cycles) - 1 - k).click()
            p.settle()
            p.page.locator("#plot-pressures").scroll_into_view_if_needed()
            p.page.screenshot(path=str(shots / f"{name}-cycle.png"))


def study_checks(p, d, shots):
    meta = json.loads((d / "study.json").read_text())
    with open(d / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    p.common_checks("sweep", shots, min_plots=1)
    shown = p.js("() => document.querySelectorAll('#design tbody tr').length")
    check(shown == len(rows), f"sweep: the design table shows every row of results.csv ({shown} of {len(rows)})")
    heads = p.js("() => [...document.querySelectorAll('#design thead th')].map((h) => h.textContent)")
    k = heads.index("piston.mass_kg")
    p.page.locator("#design thead th").nth(k).click()
    first = p.js(f"() => document.querySelector('#design tbody tr').children[{k}].title")
    check(float(first) == min(float(r["piston.mass_kg"]) for r in rows), f"sweep: a header click sorts the design table ({first})")
    p.page.fill("#design-filter", "piston.mass_kg>0.5")
    shown = p.js("() => document.querySelectorAll('#design tbody tr').length")
    want = sum(float(r["piston.mass_kg"]) > 0.5 for r in rows)
    check(shown == want, f"sweep: the filter piston.mass_kg>0.5 keeps {want} rows ({shown})")
    p.page.fill("#design-filter", "")
    p.page.select_option("#scatter-metric", "isothermal_efficiency")
    drawn = p.js("() => flpecReport.scatterPoints()")
    check(drawn == len(rows), f"sweep: the scatter draws every run ({drawn})")
    sens = meta.get("sensitivity", {})
    cells = p.js("() => [...document.querySelectorAll('#sobol tbody tr')].map((r) => [...r.children].map((c) => c.textContent))")
    bad = []
    for row in cells:
        x = sens.get(row[0], {})
        if "first" not in x:
            bad += [] if "no index" in row[1] else [row[0]]
            continue
        for i in range(len(x["keys"])):
            for j, name in ((1 + 2 * i, "first"), (2 + 2 * i, "total")):
                v = float(row[j].split(" \u00b1 ")[0])
                if not math.isclose(v, x[name][i], rel_tol=5e-6):
                    bad.append((row[0], name, i, v, x[name][i]))
    check(len(cells) == len(sens) and not bad, f"sweep: the Sobol indices shown equal study.json's ({len(cells)} metrics) {bad[:3]}")


def fit_checks(p, d, shots):
    fit = json.loads((d / "fit.json").read_text())
    p.common_checks("fit", shots, min_plots=2)
    cells = p.js("() => [...document.querySelectorAll('#parameters tbody tr')].map((r) => [...r.children].map((c) => c.title || c.textContent))")
    bad = [(c[0], c[2]) for c, q in zip(cells, fit["parameters"]) if c[0] != q["key"] or float(c[2]) != q["value"] or float(c[3]) != q["std_error"]]
    check(len(cells) == len(fit["parameters"]) and not bad, f"fit: the parameter table equals fit.json's ({len(cells)} rows) {bad}")
    n = p.js("() => flpecReport.plots[0].data[3].filter((v) => v != null).length")
    check(n == fit["rows"], f"fit: every data row is drawn ({n} of {fit['rows']})")
    t0, t1 = fit["window_s"][0] + 0.01, fit["window_s"][0] + 0.02
    p.js("([a, b]) => flpecReport.plots[0].setScale('x', {min: a, max: b})", [t0, t1])
    p.settle()
    r = p.ranges()
    check(all(abs(a - t0) < 1e-12 and abs(b - t1) < 1e-12 for a, b in r), f"fit: a zoom on one plot moves all {len(r)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--flpec", required=True, type=Path)
    ap.add_argument("--work", required=True, type=Path)
    ap.add_argument("--shots", required=True, type=Path)
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--repo", type=Path, default=Path(__file__).resolve().parents[3], help="the flpec checkout (for data/fit)")
    ap.add_argument("--t-end-s", type=float, default=None,
                    help="shorten the runs to this duration [s] (default: each scenario's own, 1 s and 10 s)")
    a = ap.parse_args()
    w = a.work
    if w.exists():
        shutil.rmtree(w)
    w.mkdir(parents=True)
    a.shots.mkdir(parents=True, exist_ok=True)
    short = ["--set", f"simulation.t_end_s={a.t_end_s}"] if a.t_end_s else []

    print("making the folders", flush=True)
    flpec(a.flpec, "run", "closed-loop", *short, "--out", w / "closed-loop", "--no-plots", "--quiet", "--report")
    flpec(a.flpec, "run", "closed-loop", *short, "--set", "piston.mass_kg=0.9", "--out", w / "closed-loop-heavy", "--no-plots", "--quiet", "--report")
    if not a.t_end_s:
        flpec(a.flpec, "run", "closed-loop", "--set", "simulation.t_end_s=10", "--out", w / "closed-loop-10s", "--no-plots", "--quiet", "--report")
    flpec(a.flpec, "run", "air-supply", *short, "--out", w / "air-supply", "--no-plots", "--quiet", "--report")
    # A run cut off while writing: summary.json never written, trace.csv ends mid-line.
    shutil.copytree(w / "closed-loop", w / "cut")
    (w / "cut" / "summary.json").unlink()
    (w / "cut" / "report.html").unlink()
    text = (w / "cut" / "trace.csv").read_text()
    (w / "cut" / "trace.csv").write_text(text[: int(len(text) * 0.6)])
    (w / "empty").mkdir()
    (w / "empty" / "notes.txt").write_text("not a run\n")

    flpec(a.flpec, "sweep", "closed-loop", "--vary", "piston.mass_kg=0.35:0.7", "--vary", "supply.pressure_pa=550e3:800e3",
          "--design", "sobol:64", "--sensitivity", "--set", "simulation.t_end_s=0.1", "--out", w / "sweep", "--no-plots", "--quiet")
    flpec(a.flpec, "report", w / "sweep", "--quiet")
    flpec(a.flpec, "sweep", "closed-loop", "--vary", "piston.mass_kg=0.35:0.7", "--vary", "supply.pressure_pa=150e3:800e3:log",
          "--design", "grid:3", "--set", "simulation.t_end_s=0.1", "--out", w / "grid", "--no-plots", "--quiet")
    flpec(a.flpec, "report", w / "grid", "--quiet")
    flpec(a.flpec, "optimize", "closed-loop", "--vary", "piston.mass_kg=0.35:0.9", "--maximize", "isothermal_efficiency",
          "--budget", "16", "--set", "simulation.t_end_s=0.2", "--out", w / "optimize", "--quiet")
    flpec(a.flpec, "report", w / "optimize", "--quiet")
    flpec(a.flpec, "fit", "--file", a.repo / "data/fit/injection.fit.toml", "--out", w / "fit", "--no-plots", "--quiet")
    flpec(a.flpec, "report", w / "fit", "--quiet")
    flpec(a.flpec, "report", w / "closed-loop", w / "closed-loop-heavy", "--out", w / "overlay.html", "--quiet")
    flpec(a.flpec, "report", w / "cut", "--quiet")
    p = flpec(a.flpec, "report", w / "empty", status=2)
    check("not a run, study or fit folder" in p.stderr and "notes.txt" in p.stderr,
          f"a folder that is no run gets exit 2 and says so: {p.stderr.strip()}")
    p = flpec(a.flpec, "report", w / "closed-loop", w / "nowhere", status=2)
    check("nowhere" in p.stderr, f"a second folder that does not exist gets exit 2: {p.stderr.strip()}")

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=a.chromium, args=["--no-sandbox"])
        for name in ["closed-loop", "air-supply"] + ([] if a.t_end_s else ["closed-loop-10s"]):
            print(f"{name} report", flush=True)
            html = w / name / "report.html"
            size = html.stat().st_size
            rows = sum(1 for _ in open(w / name / "trace.csv")) - 1
            check(size < 5e6, f"{name}: report size {size / 1e6:.2f} MB for {rows} rows of trace.csv (bar 5 MB)")
            page = Page(browser, html)
            run_report_checks(page, name, [w / name], a.shots)
            if short:
                scenario = page.js("() => document.querySelector('#main').textContent")
                check("--set " + short[1] in scenario, f"{name}: the report names the override --set {short[1]}")
            if name == "air-supply":
                check(page.js("() => !!document.getElementById('plot-energy')"), f"{name}: energy per cycle is plotted (finite reservoir)")
                check("reservoir" in page.js("() => flpecReport.plotIds"), f"{name}: the reservoir is plotted")

        print("overlay report", flush=True)
        page = Page(browser, w / "overlay.html")
        run_report_checks(page, "overlay", [w / "closed-loop", w / "closed-loop-heavy"], a.shots, overlay=True)
        labels = page.js("() => flpecReport.plots[0].series.slice(1).map((s) => s.label)")
        check(any(l.endswith("(A)") for l in labels) and any(l.endswith("(B)") for l in labels),
              f"overlay: both runs drawn in one plot ({labels})")
        check("--set piston.mass_kg=0.9" in page.js("() => document.querySelector('#main').textContent"),
              "overlay: B's override --set piston.mass_kg=0.9 is shown")
        diff = page.js("() => [...document.querySelectorAll('#scenario-diff tbody tr')].map((r) => [...r.children].map((c) => c.textContent))")
        check(diff == [["piston.mass_kg", "0.6", "0.9"]] or (len(diff) == 1 and diff[0][0] == "piston.mass_kg" and diff[0][2] == "0.9"),
              f"overlay: the one key that differs between the scenarios is named ({diff})")
        diff = page.js("() => document.querySelectorAll('#numbers th').length")
        check(diff >= 3, "overlay: the summary tables have columns A, B and B - A")

        print("cut-short run report", flush=True)
        page = Page(browser, w / "cut" / "report.html")
        page.common_checks("cut", a.shots, min_plots=4)
        banner = page.js("""() => { const b = document.getElementById('incomplete');
            return b ? [b.textContent, getComputedStyle(b).backgroundColor, b.getBoundingClientRect().top] : null; }""")
        check(banner is not None and "summary.json is missing" in banner[0] and "cut short" in banner[0],
              f"cut: the report says at the top what is missing ({banner and banner[0][:120]})")
        if banner:
            r, g, b = [int(x) for x in banner[1][banner[1].index("(") + 1: -1].split(",")[:3]]
            check(r > 150 and g < 60 and b < 60 and banner[2] < 200, f"cut: the banner is red and at the top ({banner[1]}, {banner[2]:.0f} px)")

        print("study report", flush=True)
        study_checks(Page(browser, w / "sweep" / "report.html"), w / "sweep", a.shots)
        print("grid sweep report", flush=True)
        page = Page(browser, w / "grid" / "report.html")
        page.common_checks("grid", a.shots, min_plots=1)
        check(page.js("() => flpecReport.scatterMode") == "heat map" and page.js("() => flpecReport.scatterPoints()") == 9,
              "grid: a 3 x 3 grid over the two inputs is drawn as a heat map of 9 cells")
        check(page.js("() => document.querySelector('#sobol')") is None, "grid: no Sobol table without --sensitivity")
        print("optimize report", flush=True)
        page = Page(browser, w / "optimize" / "report.html")
        page.common_checks("optimize", a.shots, min_plots=2)
        with open(w / "optimize" / "history.csv", newline="") as f:
            history = list(csv.DictReader(f))
        n = page.js("() => flpecReport.plots[0].data[1].filter((v) => v != null).length")
        check(n == sum(1 for r in history if r.get("objective", "") not in ("", "nan")),
              f"optimize: the convergence plot has every evaluation's objective ({n} of {len(history)} rows)")
        check(page.js("() => document.querySelectorAll('#design tbody tr').length") == len(history), "optimize: history.csv in the table")
        print("fit report", flush=True)
        fit_checks(Page(browser, w / "fit" / "report.html"), w / "fit", a.shots)
        browser.close()

    print(f"{len(FAILURES)} failed" if FAILURES else "all passed", flush=True)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
