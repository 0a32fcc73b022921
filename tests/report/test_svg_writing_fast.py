"""The report's SVG writing shortcuts: each gives the same bytes as the slower way it replaces.

``compact_svg`` takes matplotlib's path data of moves and lines straight from its numbers to relative
moves; the truth is the two passes it replaced, each number rounded to 0.1 pt as text (Python's
correctly rounded ``f"{v:.1f}"``), then the rounded path made relative (``relative_path_data``,
itself checked against the SVG path grammar in ``test_figures_fast.py``).
"""

from __future__ import annotations

import random
import re

import pytest

#: path data after a space, as the old second pass found it
_PATH_DATA = re.compile(r' d="([^"]*)"')


def _two_passes(svg: str) -> str:
    """What ``compact_svg`` did to geometry before: every number rounded as text, then path data
    after a space made relative."""
    from labfric.report import figures as f

    svg = f._GEOMETRY.sub(lambda m: m.group(1) + " ".join(f._DECIMALS.sub(f._round, m.group(2)).split()) + '"', svg)
    return _PATH_DATA.sub(lambda m: f' d="{f.relative_path_data(m.group(1))}"', svg)


def _number(rng: random.Random) -> str:
    """A coordinate as matplotlib writes it (up to 6 decimals, no trailing zeros), a third of them
    exact hundredths ending in 5 or near it: the halves where rounding 10 v in binary goes wrong."""
    kind = rng.random()
    if kind < 0.35:
        text = f"{rng.randint(-5000, 5000) / 100:.2f}"
    elif kind < 0.5:
        text = f"{rng.randint(-3000, 3000) / 10:.1f}"
    elif kind < 0.6:
        text = str(rng.randint(-300, 300))
    else:
        text = f"{rng.uniform(-500.0, 500.0):.6f}"
    text = text.rstrip("0").rstrip(".") if "." in text else text
    return "0" if text in ("-0", "") else text


def test_path_data_in_one_pass_is_the_two_passes_byte_for_byte():
    from labfric.report.figures import _GEOMETRY, _geometry, _plain_lines_relative

    rng = random.Random(11)
    halves = 0
    for _ in range(1500):
        parts = [f"{'M' if i == 0 or rng.random() < 0.1 else 'L'} {_number(rng)} {_number(rng)} \n"
                 for i in range(rng.randint(1, 10))]
        d = "".join(parts)
        halves += sum(n.endswith("5") and len(n.split(".")[-1]) == 2 for n in d.split()[1::3])
        assert _plain_lines_relative(d) is not None  # the one-pass route is the one taken
        svg = f'<path d="{d}" style="fill: none"/><use x="{_number(rng)}" y="{_number(rng)}"/>'
        assert _GEOMETRY.sub(_geometry, svg) == _two_passes(svg), d
    assert halves > 200  # the halves were there to be got wrong
    # worked by hand: 0.35, 1.05, 2.65 and -0.05 are 0.3499.., 1.0500..04, 2.6499.. and -0.0500..03 in
    # binary, so to one decimal 0.3, 1.1, 2.6, -0.1 (though 10 * 0.35 == 3.5 in floating point rounds to 4)
    assert _GEOMETRY.sub(_geometry, '<path d="M 0.35 1.05 \nL 2.65 -0.05 \n"/>') == '<path d="m.3 1.1 2.3-1.2"/>'


@pytest.mark.parametrize("d", ["M 0 324 \nL 460.8 324 \nL 460.8 0 \nz\n", "M 1 2 \nC 1.25 2.25 3.35 4 5 6 \n",
                               "M 1e-05 2 \nL 3 4 \n", "M 0 0 \nH 5 \n", "M -.55 1 \nL 2 2 \n"])
def test_other_path_data_takes_the_two_passes(d):
    from labfric.report.figures import _GEOMETRY, _geometry, _plain_lines_relative

    assert _plain_lines_relative(d) is None
    svg = f'<path d="{d}"/>'
    assert _GEOMETRY.sub(_geometry, svg) == _two_passes(svg)


#: matplotlib's default style, and another one (other marker sizes, edge widths, a dashed grid)
STYLES = [{}, {"lines.markersize": 4.0, "lines.markeredgewidth": 1.5, "grid.linestyle": "--", "font.size": 9.0,
               "axes.prop_cycle": __import__("matplotlib").cycler(color=["#aa3377", "k", "#66ccee"])}]


def _marker_figure():
    """Lines with markers as the report draws them: points and lines, NaN gaps, points beyond the
    view, half-transparent markers, black ones without an edge (a <use> without a style), every
    other point marked, a legend (its own markers), an error bar's caps, a scatter, a log axis and
    a second panel."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 3.2))
    ax1, ax2 = fig.subplots(1, 2)
    x = np.geomspace(1e-3, 10.0, 25)
    y = np.sqrt(x)
    y[7] = np.nan
    ax1.plot(x, y, "o-", ms=3, label="with a gap")
    ax1.plot(x, 0.5 * y, "s", mfc="none", alpha=0.5, label="open squares")
    ax1.plot(x, 0.3 * y, "^", mew=0, color="k", markevery=2, label="every other")  # no style at all
    ax1.errorbar(x[::5], 0.2 * y[::5], yerr=0.05, fmt="D", capsize=2, label="error bars")
    ax1.set_xscale("log")
    ax1.set_xlim(1e-2, 3.0)  # points on both sides outside the view
    ax1.legend(fontsize=7.5)
    ax2.scatter([0.1, 0.5, 0.9], [1.0, 2.0, 1.5], s=12)
    ax2.plot([0.0, 1.0], [0.0, 2.0], "x--", ms=6, mew=1.2)
    ax2.plot([0.5], [1.0], "+", color="#123456")
    ax2.grid(True)
    return fig


def _svg(fig, context=None, options=None) -> str:
    import io
    from contextlib import nullcontext

    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "t"}), (context or nullcontext()):
        fig.savefig(buf, format="svg", metadata={"Date": None}, **(options or {}))
    return buf.getvalue()


@pytest.mark.parametrize("style", STYLES)
def test_markers_written_at_once_change_no_byte(style):
    """Every line's markers written in one string against matplotlib writing one ``<use>`` at a
    time: the same SVG byte for byte, under two styles; and the shortcut was taken."""
    import matplotlib
    from matplotlib.backends.backend_svg import RendererSVG

    from labfric.report import shortcuts_svg

    with matplotlib.rc_context(style):
        plain = _svg(_marker_figure())
        taken = []
        original = shortcuts_svg._marker_points

        def counted(*args):
            points = original(*args)
            taken.append(points is not None and len(points) > 1)
            return points

        shortcuts_svg._marker_points = counted
        try:
            fast = _svg(_marker_figure(), shortcuts_svg._markers_written_at_once())
        finally:
            shortcuts_svg._marker_points = original
    assert plain.count("<use ") > 100 and sum(taken) >= 5
    assert fast == plain
    assert RendererSVG.draw_markers.__module__ == "matplotlib.backends.backend_svg"  # put back


def test_marker_points_are_the_segments_matplotlib_walks():
    """``_marker_points`` against ``Path.iter_segments``' own walk (the last vertex of each segment,
    NaNs dropped, clipped), and None for a path with curves (which matplotlib walks itself)."""
    import numpy as np
    from matplotlib.path import Path
    from matplotlib.transforms import Affine2D

    from labfric.report.shortcuts_svg import _marker_points

    rng = np.random.default_rng(5)
    vertices = rng.normal(size=(200, 2)) * 50
    vertices[[3, 50, 51]] = np.nan
    path, transform = Path(vertices), Affine2D().scale(2.0, -1.5).translate(10.0, 300.0)
    clip = (0, 0, 300.0, 200.0)
    walked = [v[-2:] for v, _ in path.iter_segments(transform, clip=clip, simplify=False) if len(v)]
    np.testing.assert_array_equal(_marker_points(path, transform, clip), np.array(walked))
    curved = Path([[0, 0], [1, 1], [2, 0]], [Path.MOVETO, Path.CURVE3, Path.CURVE3])
    assert _marker_points(curved, transform, clip) is None


@pytest.mark.parametrize("style", STYLES)
def test_legend_place_found_for_the_layout_serves_the_drawing(style, monkeypatch):
    """A legend placed by loc="best", measured and drawn as ``to_svg`` does (the report's margins
    from an SVG renderer, then savefig's own renderer): the same SVG byte for byte with the
    legend's place remembered as without, and its best place searched for once per axes geometry
    (before and after the margins move the axes), not once more for the drawing's renderer."""
    import matplotlib
    from matplotlib.legend import Legend

    from labfric.report import shortcuts
    from labfric.report.figures import _fixed_layout

    searches = [0]
    original = Legend._find_best_position

    def counted(*args, **kwargs):
        searches[0] += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(Legend, "_find_best_position", counted)

    def drawn(remembered: bool) -> str:
        searches[0] = 0
        fig = _marker_figure()
        context = shortcuts._legend_placed_once_per_pass() if remembered else None
        with matplotlib.rc_context(style), (context or __import__("contextlib").nullcontext()):
            options = _fixed_layout(fig)
            assert options == {}  # the margins hold every label: the legend's place is asked of one geometry
            return _svg(fig)

    plain, plain_searches = drawn(False), searches[0]
    assert drawn(True) == plain
    assert searches[0] == 2 < plain_searches


def _legend_figure():
    """Legends as the report's plugins make them: two columns with a title, one spread over the axes
    (``mode="expand"``: its box's width set as it is drawn), one outside the axes on the figure, one
    with a multi-line label, and ``_marker_figure``'s own."""
    fig = _marker_figure()
    ax1, ax2 = fig.axes[:2]
    ax2.legend(["a rising line", "a mark\nin two lines"], title="what", ncol=2, loc="upper left")
    ax1.legend(ncol=2, mode="expand", loc="lower left", bbox_to_anchor=(0.0, 1.02, 1.0, 0.2), fontsize=7.5)
    fig.legend(["one", "two"], loc="outside right upper")
    return fig


@pytest.mark.parametrize("style", STYLES)
def test_packed_boxes_once_change_no_byte(style):
    """Legends packed once per box and kind of renderer against matplotlib packing them at every
    call: the same SVG byte for byte, saved as it is and cropped to what it draws (a measuring
    renderer, then the drawing's), under two styles; and fewer packings."""
    import matplotlib
    from matplotlib.offsetbox import VPacker

    from labfric.report import shortcuts_svg

    packings = [0]
    original = VPacker._get_bbox_and_child_offsets

    def counted(box, renderer):
        packings[0] += 1
        return original(box, renderer)

    VPacker._get_bbox_and_child_offsets = counted
    try:
        with matplotlib.rc_context(style):
            for options in ({}, {"bbox_inches": "tight"}):
                packings[0] = 0
                plain = _svg(_legend_figure(), options=options)
                plain_packings, packings[0] = packings[0], 0
                assert _svg(_legend_figure(), shortcuts_svg._packed_boxes_once(), options) == plain
                assert packings[0] < plain_packings / 2
    finally:
        VPacker._get_bbox_and_child_offsets = original


@pytest.mark.parametrize("style", STYLES)
def test_tick_label_boxes_of_the_layout_serve_the_drawing(style, monkeypatch):
    """Tick label boxes remembered per axis state and kind of renderer while a figure is measured
    and drawn as ``to_svg`` does: the same SVG byte for byte as measuring them at every call, and
    the drawing's renderer (savefig's, wrapping an SVG renderer) measures none the layout's SVG
    renderer measured for the same axes geometry."""
    import matplotlib
    from matplotlib.axis import Axis

    from labfric.report import shortcuts
    from labfric.report.figures import _fixed_layout

    measured: list = []
    original = Axis._get_ticklabel_bboxes

    def counted(axis, ticks, renderer):
        measured.append(type(renderer).__name__)
        return original(axis, ticks, renderer)

    monkeypatch.setattr(Axis, "_get_ticklabel_bboxes", counted)

    def drawn(remembered: bool) -> str:
        measured.clear()
        fig = _marker_figure()
        fig.text(0.5, 0.99, "a note on the figure", ha="center", va="top")  # the layout then checks the whole figure
        with matplotlib.rc_context(style), \
                (shortcuts._ticks_once_per_pass() if remembered else __import__("contextlib").nullcontext()):
            assert _fixed_layout(fig) == {}
            return _svg(fig)

    plain = drawn(False)
    assert "MixedModeRenderer" in measured
    assert drawn(True) == plain
    assert measured and "MixedModeRenderer" not in measured


@pytest.mark.parametrize("style", STYLES)
def test_text_layouts_of_the_layout_serve_the_drawing(style, monkeypatch):
    """Text layouts shared by the kind of renderer that measures: the figure measured and drawn as
    ``to_svg`` does gives the same SVG byte for byte as with layouts made at every call, and
    savefig's renderer (an SVG renderer's wrapper) lays out none of the texts the layout's SVG
    renderer laid out."""
    import matplotlib
    from matplotlib.text import Text

    from labfric.report import shortcuts
    from labfric.report.figures import _fixed_layout

    monkeypatch.setattr(shortcuts, "_TEXT_LAYOUTS", {})
    laid_out: list = []
    original = Text._get_layout

    def counted(text, renderer):
        laid_out.append((type(renderer).__name__, text.get_text()))
        return original(text, renderer)

    monkeypatch.setattr(Text, "_get_layout", counted)

    def drawn(shared: bool) -> str:
        laid_out.clear()
        fig = _marker_figure()
        fig.text(0.5, 0.99, "a note on the figure", ha="center", va="top")
        with matplotlib.rc_context(style), \
                (shortcuts._text_layouts_shared() if shared else __import__("contextlib").nullcontext()):
            assert _fixed_layout(fig) == {}
            return _svg(fig)

    plain = drawn(False)
    measured = {s for kind, s in laid_out if kind == "RendererSVG"}
    assert drawn(True) == plain
    again = [s for kind, s in laid_out if kind == "MixedModeRenderer" and s in measured]
    assert measured and not again
