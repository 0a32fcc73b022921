"""The report's figure path: SVGs compacted without losing what they refer to, ids unique in a
page, margins that never clip a label, text never below 10 px at the page's scale, the shared
text caches changing no byte, and sections drawn in worker processes in their order."""

from __future__ import annotations

import os
import re

import pytest


def _figure(ylabel: str = "y", layout: str | None = "constrained"):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4.0, 3.0), layout=layout)
    ax = fig.subplots()
    ax.plot([1e-3, 1e-1, 1e1], [1.0, 2.0, 3.0], "o-", label="a line")
    ax.set_xscale("log")
    ax.set_xlabel("sliding speed (m/s)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=6)
    return fig


def test_compact_svg_keeps_every_referenced_id_and_drops_the_rest():
    from labfric.report.figures import to_svg

    svg = to_svg(_figure())
    ids = re.findall(r'\sid="([^"]+)"', svg)
    refs = set(re.findall(r'(?:url\(|href=")#([^)"]+)', svg))
    assert refs and refs == set(ids)  # every reference resolves, and no id is left unreferenced
    assert "<metadata>" not in svg and "\n " not in svg
    assert not re.search(r'\sd="[^"]*\d\.\d\d', svg)  # coordinates to 0.1 pt


def test_unique_svg_ids_prefix_each_figure_and_its_references_not_colours():
    from labfric.report.figures import to_svg, unique_svg_ids

    one = to_svg(_figure())
    page = unique_svg_ids(f"<p>a</p>{one}<p>b</p>{one}")
    ids = re.findall(r'\sid="([^"]+)"', page)
    assert len(ids) == len(set(ids)) == 2 * len(re.findall(r'\sid="', one))
    assert set(re.findall(r'(?:url\(|href=")#([^)"]+)', page)) == set(ids)
    assert page.count("#ffffff") == 2 * one.count("#ffffff")  # a colour is not an id


def test_relative_path_data_keeps_every_point_to_the_tenth():
    """The SVG path grammar (SVG 1.1, 8.3): lower-case commands are relative to the current point, a
    bare pair after 'm' or 'l' is another 'l', after 'z' the current point is the subpath's start.
    Worked by hand: (10,20) (10.5,19.5) (12,19.5) closed, then from (10,20) a move to (1,1) and a
    cubic to (4,4) with control points (2,2) and (3,3)."""
    from labfric.report.figures import relative_path_data

    assert relative_path_data("M 10 20 L 10.5 19.5 L 12 19.5 z M 1 1 C 2 2 3 3 4 4 z") == \
        "m10 20 .5-.5 1.5 0zm-9-19c1 1 2 2 3 3z"
    assert relative_path_data("M 0 -3.2 L -1 -3.2 L -1 0") == "m0-3.2-1 0 0 3.2"
    # moves and lines alone (numpy's path): a second move is relative to the current point too
    assert relative_path_data("M 1 1 L 2 2 M 5 5 L 5 6") == "m1 1 1 1m3 3 0 1"
    assert relative_path_data("L 0.5 0.5 L 0 0") == "l.5 .5-.5-.5"
    # finer than a tenth or a command matplotlib does not write: kept as it is
    assert relative_path_data("M 0 0 L 0.05 1") == "M 0 0 L 0.05 1"
    assert relative_path_data("M 0 0 H 5") == "M 0 0 H 5"


def test_compact_svg_short_ids_and_plain_href():
    from labfric.report.figures import to_svg

    svg = to_svg(_figure())
    ids = re.findall(r'\sid="([^"]+)"', svg)
    assert ids and all(re.fullmatch(r"[a-z]{1,2}", i) for i in ids)
    assert "xlink:href" not in svg and 'href="#' in svg


def test_page_holds_each_class_rule_once_in_its_head():
    """Two figures alike: every class either uses is defined once, in the head, with the rule the
    figure itself carried; no SVG keeps a style sheet of its own; no rotation by 0 degrees is left."""
    from labfric.report.figures import to_svg, unique_svg_ids

    one = to_svg(_figure())
    own = dict(re.findall(r"\.(s[0-9a-f]{7})\{([^{}]*)\}", one))
    page = unique_svg_ids(f"<html><head><title>t</title></head><body>{one}{one}</body></html>")
    head, body = page.split("</head>")
    assert dict(re.findall(r"\.(s[0-9a-f]{7})\{([^{}]*)\}", head)) == own
    assert head.count(".s") == len(own) and "<style>.s" not in body
    assert set(re.findall(r'class="(s[0-9a-f]{7})"', body)) <= set(own)
    assert "rotate(-0 " not in one and "rotate(0 " not in one


def test_paths_clipped_alike_share_one_clip():
    from labfric.report.figures import _clip_runs_grouped

    svg = ('<path clip-path="url(#a)" d="m0 0 1 1"/><path clip-path="url(#a)" d="m2 2 1 1"/>'
           '<path clip-path="url(#b)" d="m3 3 1 1"/>')
    assert _clip_runs_grouped(svg) == ('<g clip-path="url(#a)"><path d="m0 0 1 1"/><path d="m2 2 1 1"/></g>'
                                       '<path clip-path="url(#b)" d="m3 3 1 1"/>')


@pytest.mark.parametrize("layout", ["constrained", None])
def test_margins_hold_every_label_inside_the_canvas(layout):
    """A long, large y label and a legend: after the report's layout, the figure's tight box (what
    it draws) lies inside the canvas it is saved on, so nothing is clipped."""
    from matplotlib.backends.backend_svg import RendererSVG
    import io

    from labfric.report.figures import _prepare

    fig = _figure("a long label of a quantity (unit)\nin two lines", layout)
    fig.axes[0].yaxis.label.set_fontsize(14)
    options = _prepare(fig)
    fig.set_dpi(72)
    w, h = fig.get_size_inches()
    box = fig.get_tightbbox(RendererSVG(w * 72, h * 72, io.StringIO()))
    if options.get("bbox_inches") != "tight":  # else the canvas grows to what is drawn
        assert box.x0 >= -0.03 and box.y0 >= -0.03 and box.x1 <= w + 0.03 and box.y1 <= h + 0.03
    assert fig.get_layout_engine() is None or layout is None


def test_no_text_smaller_than_7_5_pt():
    """7.5 pt is 10 px at the page's scale of 1 (96 px per 72 pt): the legend asked for 6 pt."""
    from labfric.report.figures import MIN_FONT_PT, to_svg

    assert MIN_FONT_PT * 96 / 72 == pytest.approx(10.0)
    fig = _figure()
    fig.axes[0].tick_params(labelsize=5)
    svg = to_svg(fig)
    sizes = [float(x) for x in re.findall(r"font-size: ([\d.]+)px", svg)]
    # mathtext exponents are 70 % of their label's size by design; every base size is >= 7.5
    assert max(sizes) >= MIN_FONT_PT and min(sizes) >= 0.7 * MIN_FONT_PT - 1e-9


def test_shared_text_caches_change_no_byte(monkeypatch):
    """The same figure drawn by matplotlib alone (a new renderer, its own caches) and with the
    report's shared mathtext and text-extent caches (its drawing shortcuts off: they regroup what is
    drawn, ``test_report_drawing_shortcuts_draw_the_same``): the same SVG, byte for byte."""
    import io

    import matplotlib

    import labfric.report.shortcuts as shortcuts
    from labfric.report.figures import shared_text_caches

    monkeypatch.setattr(shortcuts, "shortcuts_apply", lambda version=None: False)

    def draw(shared: bool) -> str:
        fig = _figure(layout=None)
        buf = io.StringIO()
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}):
            if shared:
                with shared_text_caches():
                    fig.savefig(buf, format="svg", metadata={"Date": None})
            else:
                fig.savefig(buf, format="svg", metadata={"Date": None})
        return buf.getvalue()

    plain = draw(False)
    assert draw(True) == plain and draw(True) == plain  # the second time from the caches


def _drawn(fig, shortcuts: bool) -> dict:
    """What the SVG renderer is asked to draw, recorded at its three drawing calls: every line
    segment (each subpath of each path, in canvas points, with its colour, width, alpha, dashes, caps,
    joins and clip), every mark (its marker, style and position) as counts, and the texts in their
    order (string, position, size, angle). Two drawings that record the same draw the same picture
    (in SVG a subpath strokes as a path of its own; marks and texts are independent elements)."""
    import io
    from collections import Counter

    import matplotlib
    import numpy as np
    from matplotlib.backends.backend_svg import RendererSVG
    from matplotlib.path import Path

    from labfric.report.figures import shared_text_caches

    record = {"segments": Counter(), "marks": Counter(), "texts": []}
    original = RendererSVG.draw_path, RendererSVG.draw_markers, RendererSVG.draw_text

    def style(gc, face) -> tuple:
        box = gc.get_clip_rectangle()
        clip, clip_transform = gc.get_clip_path()
        return (tuple(np.round(gc.get_rgb(), 6)), gc.get_linewidth(), gc.get_alpha(), repr(gc.get_dashes()),
                gc.get_capstyle(), gc.get_joinstyle(), None if face is None else tuple(np.round(face, 6)),
                None if box is None else tuple(np.round(box.bounds, 2)),
                None if clip is None else tuple(np.round(clip_transform.transform(clip.vertices), 2).ravel()))

    def draw_path(self, gc, path, transform, rgbFace=None):
        sub: list = []
        for vertices, code in list(path.iter_segments(transform, remove_nans=True, simplify=False)) + [((), None)]:
            if code in (Path.MOVETO, None) and sub:
                record["segments"][(style(gc, rgbFace), tuple(sub))] += 1
                sub = []
            if code is not None:
                sub.append((code, tuple(np.round(vertices, 2))))
        return original[0](self, gc, path, transform, rgbFace)

    def draw_markers(self, gc, marker_path, marker_trans, path, trans, rgbFace=None):
        shape = tuple(np.round(marker_trans.transform(marker_path.vertices), 3).ravel())
        for vertices, _ in path.iter_segments(trans, simplify=False):
            record["marks"][(style(gc, rgbFace), shape, tuple(np.round(vertices[-2:], 2)))] += 1
        return original[1](self, gc, marker_path, marker_trans, path, trans, rgbFace)

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
        record["texts"].append((s, round(x, 2), round(y, 2), prop.get_size_in_points(), angle, repr(gc.get_rgb())))
        return original[2](self, gc, x, y, s, prop, angle, ismath, mtext)

    RendererSVG.draw_path, RendererSVG.draw_markers, RendererSVG.draw_text = draw_path, draw_markers, draw_text
    try:
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}):
            if shortcuts:
                with shared_text_caches():
                    fig.savefig(io.StringIO(), format="svg", metadata={"Date": None})
            else:
                fig.savefig(io.StringIO(), format="svg", metadata={"Date": None})
    finally:
        RendererSVG.draw_path, RendererSVG.draw_markers, RendererSVG.draw_text = original
    return record


def _busy_figure():
    """What the report's figures hold: two panels, log axes over three decades (minor ticks, most
    of them unlabelled, several beyond the view) and over less than one (labelled minor ticks), a
    linear axis with an offset, rotated tick labels, a legend, a colour bar, a twin axis."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 3.8))
    ax1, ax2 = fig.subplots(1, 2)
    x = np.geomspace(2e-4, 3e-1, 40)
    ax1.loglog(x, 1e6 * x ** 0.3, "o-", ms=2.5, label="G'")
    ax1.loglog(x, 3e5 * x ** 0.5, "s--", ms=2.0, label="G''")
    ax1.set_xlabel("frequency (Hz)")
    ax1.set_ylabel("modulus (Pa)")
    ax1.legend(fontsize=7.5, ncol=2)
    ax1.tick_params(axis="x", labelrotation=30)
    ax1.grid(True, which="both", lw=0.3, alpha=0.5)
    twin = ax1.twinx()
    twin.plot(x, np.linspace(0.1, 0.4, x.size), color="k", lw=0.8)
    twin.set_ylabel("tan δ")
    image = ax2.imshow(np.arange(12.0).reshape(3, 4) + 1000.0, cmap="viridis")
    fig.colorbar(image, ax=ax2, label="°C")
    ax2.set_yscale("linear")
    ax2.grid(True, alpha=0.3)
    fig2_ax = fig.add_axes((0.62, 0.6, 0.1, 0.25))
    fig2_ax.semilogy([1, 2, 3], [2.0, 3.0, 5.0])  # less than a decade: matplotlib labels minor ticks
    return fig


def test_report_drawing_shortcuts_draw_the_same():
    """The report's shortcuts inside ``shared_text_caches`` (ticks located and measured once per
    axis state, only the minor ticks in view made, new ticks copied from the first, text layouts
    shared, markers copied shallow, the ticks of an axis drawn as runs: grid lines as one path, marks
    as one line of marks) against matplotlib drawing the same figure on its own: the same measuring
    pass (``tight_layout``'s margins from an SVG renderer), then the same segments, marks and texts
    (``_drawn``), the texts in the same order, and fewer drawing calls."""
    import io

    import matplotlib
    from matplotlib._tight_layout import get_subplotspec_list, get_tight_layout_figure
    from matplotlib.backends.backend_svg import RendererSVG

    from labfric.report.figures import shared_text_caches

    def laid_out(shortcuts: bool):
        fig = _busy_figure()
        fig.set_dpi(72)
        width, height = fig.get_size_inches() * 72
        axes = [ax for ax in fig.axes if ax.get_subplotspec() is not None]
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}):
            renderer = RendererSVG(width, height, io.StringIO())
            if shortcuts:
                with shared_text_caches():
                    adjust = get_tight_layout_figure(fig, axes, get_subplotspec_list(axes), renderer, pad=1.08)
            else:
                adjust = get_tight_layout_figure(fig, axes, get_subplotspec_list(axes), renderer, pad=1.08)
        fig.subplots_adjust(**adjust)
        return adjust, fig

    plain_adjust, plain_fig = laid_out(False)
    adjust, fig = laid_out(True)
    assert adjust == plain_adjust
    plain, drawn = _drawn(plain_fig, False), _drawn(fig, True)
    assert drawn == plain
    assert _drawn(laid_out(True)[1], True) == plain  # the second time from the shared text layouts
    with shared_text_caches():  # one context over both passes, as to_svg holds it: the ticks of the layout reused
        one_adjust, one_fig = laid_out(True)
        assert one_adjust == plain_adjust and _drawn(one_fig, True) == plain
    assert sum(plain["marks"].values()) > 60 and sum(plain["segments"].values()) > 40  # ticks and grid lines drawn

    def calls(shortcuts: bool) -> int:
        count = [0]
        original = RendererSVG.draw_path, RendererSVG.draw_markers

        def path(self, *args, **kwargs):
            count[0] += 1
            return original[0](self, *args, **kwargs)

        def markers(self, *args, **kwargs):
            count[0] += 1
            return original[1](self, *args, **kwargs)

        RendererSVG.draw_path, RendererSVG.draw_markers = path, markers
        try:
            _drawn(laid_out(shortcuts)[1], shortcuts)
        finally:
            RendererSVG.draw_path, RendererSVG.draw_markers = original
        return count[0]

    assert calls(True) < calls(False) / 2  # the ticks' grid lines and marks drawn by the run, not one by one


def test_sections_are_drawn_by_workers_in_their_order(monkeypatch):
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("the report forks drawing workers on Linux only; elsewhere it draws in its own process")
    import labfric.report.page as page

    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "2")
    monkeypatch.setattr(page, "_draw_one", lambda job: [{"title": f"{job[2] * 2}", "order": 0,
                                                          "html": str(os.getpid())}])
    jobs = [("step", n) for n in range(6)]
    drawn = page.draw_sections(None, jobs)
    assert [items[0]["title"] for items in drawn] == [str(2 * n) for n in range(6)]
    assert {items[0]["html"] for items in drawn} - {str(os.getpid())}, "drawn in this process, not by workers"


def test_drawing_workers_do_not_scan_what_they_inherit(monkeypatch):
    """A worker's collector is off (it collects once per COLLECT_EVERY_SECTIONS sections) and what it
    inherited from the parent is frozen (``gc.freeze``); the parent's collector is as before after."""
    import gc
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("the report forks drawing workers on Linux only")
    import labfric.report.page as page

    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "2")
    monkeypatch.setattr(page, "_draw_one", lambda job: [{"title": str(job[2]), "order": 0,
                                                          "html": f"{gc.isenabled()} {gc.get_freeze_count() > 0}"}])
    enabled = gc.isenabled()
    drawn = page.draw_sections(None, [("step", n) for n in range(4)])
    assert {items[0]["html"] for items in drawn} == {"False True"}
    assert gc.isenabled() == enabled and gc.get_freeze_count() == 0


def test_report_workers_from_the_environment(monkeypatch):
    from labfric.errors import UsageError
    from labfric.report.page import report_workers

    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "1")
    assert report_workers() == 1
    monkeypatch.setenv("LABFRIC_REPORT_WORKERS", "two")
    with pytest.raises(UsageError, match="LABFRIC_REPORT_WORKERS"):
        report_workers()


@pytest.mark.parametrize("column, label", [("speed_m_s", "speed (m/s)"), ("mu_hys", "µ_hys"),
                                           ("speed (m/s)", "speed (m/s)"), ("Q0_W_m3", "Q0 (W/m³)"),
                                           ("temperature_C", "temperature (°C)"), ("condition", "condition")])
def test_table_headers_in_words_with_units(column, label):
    from labfric.report.sections import column_label

    assert column_label(column) == label


def test_shortcuts_only_under_the_matplotlib_release_they_were_tested_on():
    """They replace matplotlib internals: another release draws with matplotlib alone."""
    from labfric.report.shortcuts import TESTED_MATPLOTLIB, shortcuts_apply

    assert shortcuts_apply(TESTED_MATPLOTLIB[0] + ".0") and shortcuts_apply(TESTED_MATPLOTLIB[0] + ".7rc1")
    assert not shortcuts_apply("3.10.1") and not shortcuts_apply("4.0.0")


def test_drawing_cost_refuses_a_file_that_is_not_a_run(tmp_path, capsys):
    """``python -m labfric.report.drawing_cost``: not a results.json, one line naming the file, exit code 2."""
    from labfric.report.drawing_cost import main

    bad = tmp_path / "results.json"
    bad.write_text('{"a": 1}', encoding="utf-8")
    assert main([str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "results.json" in err and err.startswith("labfric: error:")


def test_warming_the_report_parses_the_log_tick_labels_a_figure_then_finds_cached():
    """``warm_report_drawing`` (a run's idle core, before the drawing workers fork): afterwards a
    log axis over any four decades from 1e-20 to 1e12 draws with no mathtext parse of its labels."""
    from matplotlib.figure import Figure

    import labfric.report.figures as figures
    from labfric.report.page import warm_report_drawing

    warm_report_drawing()
    parser = figures._SHARED_TEXT_TO_PATH[0].mathtext_parser
    parsed = []
    original = parser._parser.parse
    parser._parser.parse = lambda s, *a, **k: parsed.append(s) or original(s, *a, **k)
    try:
        for low in (-19, -7, 3, 8):
            fig = Figure(figsize=(4, 3))
            ax = fig.subplots()
            ax.set_xscale("log")
            ax.set_xlim(10.0 ** low, 10.0 ** (low + 4))
            ax.set_ylim(0.0, 1.0)
            figures.to_svg(fig)
    finally:
        parser._parser.parse = original
    assert not [s for s in parsed if "10^" in s], parsed


def test_cloned_ticks_and_shared_font_entries_change_no_byte():
    """Ticks copied from the first (each part with an event registry made without matplotlib's
    constructor) and font entries read once per font: the same SVG, byte for byte, as matplotlib
    drawing the busy figure alone (its mathtext tick labels are what ask for font entries, once per
    glyph); and a copied tick's registry takes and fires a callback as matplotlib's own does."""
    import io

    import matplotlib

    import labfric.report.shortcuts as shortcuts

    def draw(fast: bool) -> str:
        fig = _busy_figure()
        buf = io.StringIO()
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}):
            if fast:
                with shortcuts._ticks_cloned(), shortcuts._font_entries_shared():
                    fig.savefig(buf, format="svg", metadata={"Date": None})
                    tick = fig.axes[0].xaxis.get_major_ticks()[-1]
                    assert getattr(tick, "_labfric_copy_of", None) is None and tick is not fig.axes[0].xaxis.majorTicks[0]
                    heard = []
                    tick.label1.add_callback(lambda artist: heard.append(artist))
                    tick.label1.pchanged()  # what matplotlib's setters call on a change
                    assert heard == [tick.label1]
                    assert not fig.axes[0].xaxis.majorTicks[0].label1._callbacks.callbacks  # the first's own is untouched
            else:
                fig.savefig(buf, format="svg", metadata={"Date": None})
        return buf.getvalue()

    plain = draw(False)
    assert plain.count("<tspan") > 20  # mathtext tick labels, a span per glyph
    assert draw(True) == plain


@pytest.mark.parametrize("style", [{}, {"xtick.major.size": 7.0, "ytick.direction": "in", "font.size": 9.0}])
def test_first_ticks_from_templates_change_no_byte(monkeypatch, style):
    """A figure built while first ticks are copied from templates (``building_shortcuts``: the
    templates made by the figure built before it) against the same figure built by matplotlib alone:
    the same SVG, byte for byte, under matplotlib's default style and under another one (its own
    templates, the default ones not used)."""
    import io

    import matplotlib

    import labfric.report.shortcuts as shortcuts

    monkeypatch.setattr(shortcuts, "_TICK_TEMPLATES", {})

    def svg(fig) -> str:
        buf = io.StringIO()
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}):
            fig.savefig(buf, format="svg", metadata={"Date": None})
        return buf.getvalue()

    from matplotlib.axis import Tick

    made_by_matplotlib = [0]
    original_init = Tick.__init__

    def counted_init(tick, *args, **kwargs):
        made_by_matplotlib[0] += 1
        original_init(tick, *args, **kwargs)

    monkeypatch.setattr(Tick, "__init__", counted_init)
    with matplotlib.rc_context(style):
        plain = svg(_busy_figure())
        with shortcuts.building_shortcuts():
            _busy_figure()  # makes the templates
            made_by_matplotlib[0] = 0
            fig = _busy_figure()
            for ax in fig.axes:  # what the drawing would ask for first
                ax.xaxis.majorTicks, ax.yaxis.minorTicks  # noqa: B018
        assert made_by_matplotlib[0] == 0  # every first tick from a template
        first = fig.axes[0].xaxis.majorTicks[0]
        assert first.axes is fig.axes[0] and first.label1.get_figure(root=False) is fig
        assert svg(fig) == plain


def test_box_unions_at_once_are_matplotlibs_unions():
    """``Bbox.union`` from all corners at once against matplotlib's own: the same edges for random
    boxes (one to thirty, corners in any order, a NaN among them, boxes a transform makes), its error
    for no box, and the busy figure's SVG the same byte for byte."""
    import io

    import matplotlib
    import numpy as np
    from matplotlib.transforms import Affine2D, Bbox, TransformedBbox

    import labfric.report.shortcuts as shortcuts

    rng = np.random.default_rng(7)
    for n in (1, 2, 7, 30):
        for _ in range(50):
            boxes = [Bbox(rng.normal(size=(2, 2)) * 100) for _ in range(n)]
            boxes.append(TransformedBbox(boxes[0], Affine2D().scale(2.0).translate(3.0, -1.0)))
            if n == 7:
                boxes[3] = Bbox([[0.0, np.nan], [1.0, 2.0]])
            plain = Bbox.union(boxes).get_points()
            with shortcuts._box_unions_at_once():
                fast = Bbox.union(boxes).get_points()
            np.testing.assert_array_equal(fast, plain)  # NaN where matplotlib gives NaN
    with pytest.raises(ValueError, match="cannot be empty"), shortcuts._box_unions_at_once():
        Bbox.union([])

    def svg(fast: bool) -> str:
        buf = io.StringIO()
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}):
            if fast:
                with shortcuts._box_unions_at_once():
                    _busy_figure().savefig(buf, format="svg", metadata={"Date": None}, bbox_inches="tight")
            else:
                _busy_figure().savefig(buf, format="svg", metadata={"Date": None}, bbox_inches="tight")
        return buf.getvalue()

    assert svg(True) == svg(False)


def test_first_tick_from_a_template_holds_what_matplotlib_gives_it(monkeypatch):
    """A first tick copied from a template against the first tick matplotlib makes for the same
    axes: the tick and each of its five parts hold the same attributes with the same values (arrays
    alike, transforms mapping points alike, fonts alike), tied to their own axes and figure."""
    import numpy as np
    from matplotlib.figure import Figure
    from matplotlib.transforms import BboxBase, Transform

    import labfric.report.shortcuts as shortcuts

    monkeypatch.setattr(shortcuts, "_TICK_TEMPLATES", {})

    def alike(a, b, depth: int = 0) -> bool:
        if isinstance(a, BboxBase):  # the clip box: the axes' box (the two figures are alike)
            return isinstance(b, BboxBase) and np.array_equal(a.bounds, b.bounds)
        if isinstance(a, Transform):
            points = np.array([[0.25, 0.5], [2.0, -1.0]])
            return isinstance(b, Transform) and np.array_equal(a.transform(points), b.transform(points))
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            return np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)
        if type(a) is not type(b):
            return False
        if type(a).__module__.startswith("matplotlib") and hasattr(a, "__dict__") and depth < 3:
            # fonts, markers, paths: the same attributes with alike values (callables by name)
            return sorted(vars(a)) == sorted(vars(b)) and all(
                alike(v, vars(b)[k], depth + 1) if not callable(v) else getattr(v, "__name__", 1) == getattr(
                    vars(b)[k], "__name__", 1) for k, v in vars(a).items() if k not in identity)
        if isinstance(a, (list, tuple)):
            return len(a) == len(b) and all(alike(x, y, depth + 1) for x, y in zip(a, b))
        return bool(a == b) or repr(a) == repr(b)

    def first_ticks(template: bool):
        fig = Figure(figsize=(4, 3))
        ax = fig.subplots()
        ax.set_xscale("log")
        return fig, ax, [ax.xaxis.majorTicks[0], ax.xaxis.minorTicks[0], ax.yaxis.majorTicks[0], ax.yaxis.minorTicks[0]]

    identity = {"_axes", "_parent_figure", "stale_callback", "_callbacks", "figure", "_marker_function"}
    plain_fig, plain_ax, plain = first_ticks(False)
    with shortcuts.building_shortcuts():
        first_ticks(True)  # the templates
        fig, ax, copied = first_ticks(True)
    for made, copy in zip(plain, copied):
        assert type(made) is type(copy) and copy.axes is ax and copy.get_figure(root=False) is fig
        for a, b in [(made, copy)] + [(getattr(made, part), getattr(copy, part)) for part in shortcuts._TICK_PARTS]:
            assert sorted(vars(a)) == sorted(vars(b))
            for name, value in vars(a).items():
                if name in identity or name in shortcuts._TICK_PARTS:
                    continue
                assert alike(value, vars(b)[name]), (type(a).__name__, name, value, vars(b)[name])
            assert b.get_figure(root=False) is fig
