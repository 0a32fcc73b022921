"""The report answers first (summary, key results), the workbook loses nothing, the page holds
together in a real browser, and a rebuild from results.json recomputes and redraws nothing."""

from __future__ import annotations

import functools
import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest


#: the tests here read the one demo run of the session (conftest's ``demo_out``): slow
pytestmark = pytest.mark.slow


def _results(out: Path) -> dict:
    return json.loads((out / "results.json").read_text())


def test_demo_writes_the_three_outputs(demo_out):
    for name in ("report.html", "results.xlsx", "results.json"):
        assert (demo_out / name).stat().st_size > 0
    res = _results(demo_out)
    assert res["failed_steps"] == []
    assert res["executed_steps"] or res["cached_steps"]


def test_report_is_self_contained(demo_out):
    html = (demo_out / "report.html").read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>")
    # nothing is fetched: no external scripts, styles, images or fonts
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)\s*=\s*['\"]?(https?:)?//", html, re.I)
    assert "@import" not in html and "url(http" not in html
    assert html.count("<svg") >= 1
    for inp in _results(demo_out)["inputs"]:
        assert f"input {inp['id']}" in html.lower()  # every input file has its section


def _main(html: str) -> str:
    return html[html.index("<main>"):]


def test_report_opens_with_the_key_results(demo_out):
    """The summary is the first thing in the page, and holds the numbers of results.json."""
    html = (demo_out / "report.html").read_text(encoding="utf-8")
    main = _main(html)
    assert main.startswith("<main><section id='summary'>")
    summary = main[: main.index("</section>")]
    res = _results(demo_out)["results"]
    tg = res["glass_transition"]["tg_tan_delta_C"]
    c1, c2 = res["mastering"]["wlf"]["C1"], res["mastering"]["wlf"]["C2"]
    c10_mpa = res["hyperelastic"]["C10_Pa"] * 1e-6
    mu_hys = res["hysteresis"]["mu_hys"]
    texts = re.sub(r"<[^>]+>", " ", summary)
    for label in ("Tg (tan δ peak)", "WLF C1", "WLF C2", "Yeoh C10", "µ_hys", "measured µ"):
        assert label in texts, label

    def shown(value: float, text: str) -> bool:
        # the summary rounds; any number in the text within its own last digit of the truth will do
        for m in re.finditer(r"-?\d+\.\d+(?:e[-+]\d+)?", text):
            digits = len(m.group().split("e")[0].split(".")[1])
            if abs(float(m.group()) - value) <= 0.51 * 10 ** (-digits) * (10 ** int(m.group().split("e")[1])
                                                                         if "e" in m.group() else 1):
                return True
        return False

    for value in (tg, c1, c2, c10_mpa, mu_hys[0], mu_hys[-1]):
        assert shown(value, texts), value
    # the counts are the run's own: analysis steps computed (as stderr counts them), input files apart
    run = _results(demo_out)
    assert f"Analysis steps: {len(run['executed_steps'])} computed, {len(run['cached_steps'])} from the results store" \
        in texts
    # every substrate by name: the measured granite profile by its input, not as a bare file name
    assert "granite: measured profile profilometer_gwyddion.txt" in texts
    # the prediction's error table says the dry error is the fit itself, the wet ones predictions
    assert "the fit itself" in texts and "a prediction: alpha from the wetting model" in texts
    # the run table is at the end and collapsed
    assert main.index("<details class='end' id='run'>") > main.index("id='step-hysteresis'")
    # the navigation is a list
    nav = html[html.index("<nav>"):html.index("</nav>")]
    assert nav.count("<li>") >= 20 and "<ul>" in nav


def test_sections_follow_their_order(demo_out):
    html = _main((demo_out / "report.html").read_text(encoding="utf-8"))
    # glass_transition has order 10, the input sections 900: the analyses lead, inputs trail
    assert html.index("id='step-glass_transition'") < html.index("id='input-dma_frequency'")
    # captions are words, not figure ids
    captions = re.findall(r"<figcaption>([^<]*)</figcaption>", html)
    assert captions and all(" " in c for c in captions), [c for c in captions if " " not in c]
    assert not re.search(r"\(um\)|μm", html)  # one spelling of micrometres


def _scalar_leaves(obj, path=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k == "_info":
                continue
            yield from _scalar_leaves(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _scalar_leaves(v, f"{path}[{i}]")
    else:
        yield path, obj


@functools.lru_cache(maxsize=2)
def _workbook_cells(path: Path):
    """Every sheet's rows (read once per session: openpyxl takes many seconds over the demo's workbook)."""
    from openpyxl import load_workbook

    wb = load_workbook(path, read_only=True)
    sheets = {}
    for ws in wb.worksheets:
        sheets[ws.title] = [list(r) for r in ws.iter_rows(values_only=True)]
    wb.close()
    return sheets


def test_workbook_holds_every_scalar_of_every_result(demo_out):
    sheets = _workbook_cells(demo_out / "results.xlsx")
    index = {row[0]: row[1] for row in sheets["index"][1:] if row and row[0]}
    res = _results(demo_out)["results"]
    assert set(index) == set(sheets), "the index names every sheet, and only those"
    for step, result in res.items():
        cells_numbers, cells_text = [], set()
        for sheet, owner in index.items():
            if owner != step:
                continue
            for row in sheets[sheet]:
                for v in row:
                    if isinstance(v, bool) or v is None:
                        cells_text.add(repr(v))
                    elif isinstance(v, (int, float)):
                        cells_numbers.append(float(v))
                    else:
                        cells_text.add(str(v))
        numbers = set(cells_numbers)
        missing = []
        for path, value in _scalar_leaves(result):
            if value is None or isinstance(value, bool):
                continue  # an empty cell / TRUE: no value of its own to find
            if isinstance(value, (int, float)):
                if float(value) not in numbers and not (isinstance(value, float) and math.isnan(value)):
                    missing.append(path)
            elif str(value)[:32000] not in cells_text:
                missing.append(path)
        assert not missing, f"{step}: {missing[:10]} (of {len(missing)}) not in the workbook"


def test_workbook_summary_and_sheet_names(demo_out):
    sheets = _workbook_cells(demo_out / "results.xlsx")
    names = list(sheets)
    assert names[:3] == ["index", "summary", "run"]  # the index first
    # one sheet per step (its tables stacked in it), not one per table: 170 sheets before
    assert len(names) == 5 + len(_results(demo_out)["results"])
    assert {"parameters", "provenance"} <= set(names)
    assert not any("~" in n for n in names) and len(set(n.lower() for n in names)) == len(names)
    summary = sheets["summary"]
    assert summary[0][:4] == ["step", "quantity", "at", "value"]
    res = _results(demo_out)["results"]
    rows = {(r[0], r[1], r[2]): r for r in summary[1:]}
    assert rows[("mastering", "WLF C1", "")][3] == pytest.approx(res["mastering"]["wlf"]["C1"])
    assert rows[("mastering", "WLF C1", "")][4] == pytest.approx(res["mastering"]["wlf_ci95"]["C1"])
    assert rows[("hyperelastic", "Yeoh C10", "")][3] == pytest.approx(res["hyperelastic"]["C10_Pa"] * 1e-6)
    assert rows[("hyperelastic", "Yeoh C10", "")][7] == "MPa"
    mu = [r for r in summary[1:] if r[0] == "hysteresis" and r[1] == "µ_hys"]
    assert [r[3] for r in mu] == pytest.approx(res["hysteresis"]["mu_hys"])
    prov = sheets["provenance"]
    assert prov[0][:4] == ["input", "file", "sha256", "reader"]
    rows = [r for r in prov[1:] if r and r[0] and r[0] != "labfric"]
    assert rows and all(len(r[2]) == 64 for r in rows)


def test_report_command_rebuilds_from_the_store_without_drawing(demo_out, tmp_path, cli):
    r = cli("report", demo_out / "results.json", "--out", tmp_path)
    assert r.code == 0, r.err
    assert "0 sections drawn" in r.err  # every section came from the fragment cache
    old = _main((demo_out / "report.html").read_text(encoding="utf-8"))
    new = _main((tmp_path / "report.html").read_text(encoding="utf-8"))
    assert old == new
    assert (tmp_path / "results.xlsx").stat().st_size > 0
    assert not (tmp_path / "results.json").exists()  # the stored results are the input, not rewritten


def test_report_command_without_the_store_uses_the_json(demo_out, tmp_path, cli):
    res = _results(demo_out)
    res["store"] = str(tmp_path / "gone.sqlite")
    # two steps are enough to show the JSON path (drawing all from JSON alone takes half a minute)
    keep = ("glass_transition", "mastering")
    res["plan"] = [s for s in res["plan"] if s in keep]
    res["results"] = {k: v for k, v in res["results"].items() if k in keep}
    src = tmp_path / "results.json"
    src.write_text(json.dumps(res))
    r = cli("report", src)
    assert r.code == 0, r.err
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "WLF C1" in html and f"{res['results']['mastering']['wlf']['C1']:.3f}" in html


def test_report_command_errors(tmp_path, cli):
    r = cli("report", tmp_path / "nope.json")
    assert r.code == 2 and "no such results file" in r.err
    bad = tmp_path / "bad.json"
    bad.write_text('{"a": 1}')
    r = cli("report", bad)
    assert r.code == 2 and "not the results.json of a scene run" in r.err


# --- a real browser -------------------------------------------------------------------------------

CHECK_JS = r"""
<script>
window.addEventListener('load', function () {
  var problems = [];
  // the page as it opens: every section folded under the contents
  var collapsedHeight = document.documentElement.scrollHeight;
  // text sizes of the summary's lead figures, in CSS px as drawn (a label's size is its base size:
  // the largest of its parts, an exponent is smaller by design)
  function textPx(svg) {
    var sizes = [];
    svg.querySelectorAll('text').forEach(function (t) {
      var ctm = t.getScreenCTM();
      if (!ctm) return;
      var scale = Math.sqrt(ctm.a * ctm.a + ctm.b * ctm.b);
      var parts = t.querySelectorAll('tspan');
      var px = 0;
      (parts.length ? Array.from(parts) : [t]).forEach(function (p) {
        px = Math.max(px, parseFloat(getComputedStyle(p).fontSize) * scale);
      });
      if (t.textContent.trim()) sizes.push(px);
    });
    return sizes.length ? Math.min.apply(null, sizes) : -1;
  }
  var leadText = Array.from(document.querySelectorAll('#summary figure svg')).map(textPx);
  var top = {};
  ['Tg (tan δ peak)', 'WLF C1', 'WLF C2', 'Yeoh C10', 'µ_hys'].forEach(function (label) {
    var q = Array.from(document.querySelectorAll('#summary .q')).find(function (e) { return e.textContent === label; });
    top[label] = q ? Math.round(q.getBoundingClientRect().bottom) : -1;
  });
  // then everything open, as printed
  document.querySelectorAll('details').forEach(function (d) { d.open = true; });
  var cards = document.querySelectorAll('main > section, main > details');
  cards.forEach(function (card) {
    var box = card.getBoundingClientRect();
    card.querySelectorAll('*').forEach(function (el) {
      if (el.closest('svg') && el.tagName.toLowerCase() !== 'svg') return;
      // content inside a scrolling wrapper may be wider than the card: it scrolls, it is not cut
      var scroller = el.closest('.tablewrap');
      var r = el.getBoundingClientRect();
      if (r.width === 0 && r.height === 0) return;
      if (scroller && scroller !== el) return;
      if (r.right > box.right + 1 || r.left < box.left - 1)
        problems.push('overflow: ' + el.tagName + ' in #' + card.id + ' (' + Math.round(r.right - box.right) + ' px)');
    });
  });
  // no table cell breaks a word across lines ("dr y"): each word of a cell is on one line
  var broken = [];
  document.querySelectorAll('td, th').forEach(function (cell) {
    var walker = document.createTreeWalker(cell, NodeFilter.SHOW_TEXT);
    var node;
    while ((node = walker.nextNode())) {
      var re = /\S+/g, m;
      while ((m = re.exec(node.data))) {
        var range = document.createRange();
        range.setStart(node, m.index);
        range.setEnd(node, m.index + m[0].length);
        var lines = new Set(Array.from(range.getClientRects()).map(function (r) { return Math.round(r.top); }));
        if (lines.size > 1 && broken.length < 20) broken.push(m[0]);
      }
    }
  });
  var figures = document.querySelectorAll('figure svg');
  var allText = [];
  figures.forEach(function (svg, i) {
    var r = svg.getBoundingClientRect();
    var style = getComputedStyle(svg);
    if (r.width < 50 || r.height < 50 || style.visibility === 'hidden' || style.display === 'none')
      problems.push('figure ' + i + ' not visible (' + r.width + ' x ' + r.height + ')');
    allText.push(textPx(svg));
  });
  var out = document.createElement('pre');
  out.id = 'labfric-check';
  out.textContent = JSON.stringify({problems: problems, figures: figures.length, top: top,
                                    height: window.innerHeight, collapsedHeight: collapsedHeight,
                                    leadText: leadText, allText: allText, broken: broken});
  document.body.appendChild(out);
});
</script>
"""


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def browser_check(html: str, folder: Path) -> dict:
    """The page in headless Chromium at 1280 x 900 with CHECK_JS: what it measured."""
    page = folder / "report.html"
    page.write_text(html.replace("</body>", CHECK_JS + "</body>"), encoding="utf-8")
    proc = subprocess.run([_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                           "--window-size=1280,900", "--virtual-time-budget=10000", f"--user-data-dir={folder / 'profile'}",
                           "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=180)
    m = re.search(r"<pre id=\"labfric-check\">(.*?)</pre>", proc.stdout, re.S)
    assert m, f"the check did not run: {proc.stderr[-2000:]}"
    import html as htmllib

    return json.loads(htmllib.unescape(m.group(1)))


#: the done-when figures of issue 23, at 1280 px
MAX_COLLAPSED_HEIGHT_PX = 8000
MIN_LEAD_TEXT_PX = 10.0


@pytest.mark.skipif(_chromium() is None, reason="no Chromium on this machine (.ci/run installs it)")
def test_report_in_a_headless_browser(demo_out, tmp_path):
    html = (demo_out / "report.html").read_text(encoding="utf-8")
    check = browser_check(html, tmp_path)
    assert check["problems"] == []
    assert check["figures"] == html.count("<figure>")
    # a newcomer finds the headline numbers without scrolling (1280 x 900 window)
    for label, bottom in check["top"].items():
        assert 0 < bottom <= check["height"], (label, bottom)
    # the page leads: folded, it is a summary and a contents, not 68,000 px of sections
    assert 0 < check["collapsedHeight"] < MAX_COLLAPSED_HEIGHT_PX
    # the summary's lead figures are read at the page's size: no text under 10 px
    assert check["leadText"] and min(check["leadText"]) >= MIN_LEAD_TEXT_PX, check["leadText"]
    # and every other figure, unfolded, at the page's width (figures.min_font_pt): 10 px to within
    # the browser's rounding of a scaled font (9.9999 px)
    small = [(i, round(px, 2)) for i, px in enumerate(check["allText"]) if 0 <= px < MIN_LEAD_TEXT_PX - 0.01]
    assert small == [], small
    # no table cell breaks a word across lines
    assert check["broken"] == []


def test_report_page_is_small_and_its_svg_ids_unique(demo_out):
    html = (demo_out / "report.html").read_text(encoding="utf-8")
    # every section but the summary folded under its title
    assert html.count("<details class='sec'") >= 40 and "<details class='sec' open" not in html
    # a rise is signed once ('-0.07 K', never '+-0.07 K')
    heat = re.findall(r"<details class='sec' id='step-heat[^']*'>.*?</details>", html, re.S)
    assert heat and not any(re.search(r"\+-\d", h) for h in heat)
    # table headers are words with units, not result keys
    assert "<th>speed_m_s</th>" not in html and "<th>test_speed_m_s</th>" not in html
    assert len(html.encode("utf-8")) < 2_000_000
    ids = re.findall(r"\sid=[\"']([^\"']+)[\"']", html)
    assert len(ids) == len(set(ids)), sorted({i for i in ids if ids.count(i) > 1})[:10]
    # every reference inside a figure points to an id of the page
    refs = set(re.findall(r'(?:url\(|href=")#([^)"]+)', html))
    assert refs <= set(ids), sorted(refs - set(ids))[:10]
    # one list of warnings per step: no warning twice in one section
    for section in re.findall(r"<details class='sec'.*?</details>", html, re.S):
        items = re.findall(r"<li>([^<]+)</li>", section)
        assert len(items) == len(set(items)), section[:200]


def test_drawing_cost_draws_a_section_as_the_page_holds_it(demo_out, registry):
    """``python -m labfric.report.drawing_cost``: a section drawn again in one process, the fragment cache
    off, has the figures the demo's page holds for it (the same captions, in order), each timed."""
    from html import unescape

    from labfric.report.drawing_cost import cost_lines, draw_every_section
    from labfric.report.view import view_of_results_json

    view = view_of_results_json(demo_out / "results.json", registry)
    view.cache_dir = None
    (drawn,) = draw_every_section(view, registry, only=["dma_frequency"])
    html = (demo_out / "report.html").read_text(encoding="utf-8")
    section = re.search(r"<details class='sec' id='input-dma_frequency'>.*?</details>", html, re.S).group(0)
    assert [unescape(c) for c, _, _ in drawn.figures] == \
        [unescape(c) for c in re.findall(r"<figcaption>(.*?)</figcaption>", section)]
    assert drawn.figures and all(t > 0 and size > 1000 for _, t, size in drawn.figures)
    assert 0 < drawn.svg_cpu_s <= drawn.cpu_s
    assert "input dma_frequency" in "\n".join(cost_lines([drawn], top=3))
