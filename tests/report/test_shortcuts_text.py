"""The text side of the report's drawing shortcuts (``labfric.report.shortcuts_text``): the tick
labels' anchors placed at once give matplotlib's boxes to the bit and the same SVG byte for byte
under matplotlib's default style and under another one, and spare matplotlib work; the warm-up
parses the common log tick labels under the keys the drawing asks."""

from __future__ import annotations

import contextlib

import pytest

#: matplotlib's default style, and another: other sizes for every kind of text, ticks inside
STYLES = ({}, {"font.size": 9.0, "xtick.labelsize": 8.5, "ytick.direction": "in", "legend.fontsize": 8.0,
               "axes.titlesize": 11.0, "legend.title_fontsize": 9.0})


def _texty_figure(rasterized: bool = False):
    """What the report's figures hold, text first: log axes with mathtext tick labels (a label at
    every decade, unlabelled minor ticks), rotated tick labels, a twin axis, an offset text, axis
    labels with mathtext, two lines, a title on the left, a legend placed by ``loc="best"`` with a
    title and a label of two lines, a legend of two columns in "expand" mode above its axes, a colour
    bar, a figure legend outside the axes (the canvas grows to it) and a figure text."""
    import numpy as np
    from matplotlib.cm import ScalarMappable
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    x = np.geomspace(1e-4, 1e1, 30)
    ax1.loglog(x, 2e5 * x ** 0.4, "o-", ms=2.0, label="$G'$", rasterized=rasterized)
    ax1.loglog(x, 1e5 * x ** 0.6, "--", label="$G''$\nloss modulus")
    ax1.set_xlabel(r"reduced frequency $\omega a_T$ (rad/s)")
    ax1.set_ylabel("modulus (Pa)")
    ax1.set_title("master curve", loc="left")
    ax1.legend(loc="best", title="moduli", fontsize=7.5)
    ax1.tick_params(axis="x", labelrotation=30)
    twin = ax1.twinx()
    twin.plot(x, np.linspace(0.1, 0.5, x.size), color="k", lw=0.8)
    twin.set_ylabel(r"tan $\delta$")
    ax2.plot([0.0, 1.0, 2.0], [1e4 + 1, 1e4 + 2.5, 1e4 + 3], label="friction")
    ax2.plot([0.0, 1.0, 2.0], [1e4 + 2, 1e4 + 1.5, 1e4 + 1], label="hysteresis")
    ax2.legend(loc="lower left", bbox_to_anchor=(0.0, 1.02, 1.0, 0.2), mode="expand", ncol=2)
    ax2.set_xlabel("sliding distance (m)")
    fig.colorbar(ScalarMappable(), ax=ax2, label="temperature (°C)")
    fig.legend(["a figure legend"], loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.text(0.01, 0.01, "a note in the corner", fontsize=7.5)
    return fig


def _svg(style: dict, rasterized: bool = False) -> str:
    import matplotlib

    from labfric.report.figures import to_svg

    with matplotlib.rc_context(style):
        return to_svg(_texty_figure(rasterized))


@pytest.mark.parametrize("style_index", range(len(STYLES)), ids=("default", "other"))
@pytest.mark.parametrize("rasterized", [False, True], ids=("vectors", "a rasterized line"))
def test_anchors_at_once_change_no_byte(monkeypatch, style_index, rasterized):
    """The figure drawn by the report (``to_svg``: the measuring pass, the drawing, every other
    shortcut on) with the anchors placed at once and without: the same SVG, byte for byte; also
    with a rasterized line (savefig's renderer draws it, as it does the colour bar, with Agg)."""
    import labfric.report.shortcuts_text as shortcuts_text

    with_it = _svg(STYLES[style_index], rasterized)
    assert with_it.count("<image") == 1 + rasterized
    monkeypatch.setattr(shortcuts_text, "_tick_label_anchors_at_once", contextlib.nullcontext)
    assert _svg(STYLES[style_index], rasterized) == with_it


def _counted(monkeypatch, owner, name: str) -> list:
    """Calls of matplotlib's own ``owner.name`` (what the shortcuts wrap), counted."""
    calls = [0]
    original = getattr(owner, name)

    def counted(*args, **kwargs):
        calls[0] += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, counted)
    return calls


def test_anchors_at_once_spare_matplotlib_work(monkeypatch):
    """With the shortcut matplotlib measures texts one by one (``Text.get_window_extent``) fewer
    times for the same figure: the shortcut is in use on the report's path (one that no longer
    applied would still pass the byte test)."""
    from matplotlib.text import Text

    import labfric.report.shortcuts_text as shortcuts_text

    def count(on: bool) -> int:
        with monkeypatch.context() as patch:
            if not on:
                patch.setattr(shortcuts_text, "_tick_label_anchors_at_once", contextlib.nullcontext)
            calls = _counted(patch, Text, "get_window_extent")
            _svg({})
            return calls[0]

    on, off = count(True), count(False)
    assert 0 < on < off / 2


def test_text_shortcuts_only_under_the_tested_matplotlib_release(monkeypatch):
    """Entered from ``drawing_shortcuts`` alone, after its release check: under another release
    matplotlib's own method stays in place while a figure is drawn."""
    from matplotlib.axis import Axis

    import labfric.report.shortcuts as shortcuts
    import labfric.report.shortcuts_text as shortcuts_text

    original = Axis._get_ticklabel_bboxes
    entered = []
    monkeypatch.setattr(shortcuts_text, "text_shortcuts", lambda: entered.append(True) or contextlib.nullcontext())
    monkeypatch.setattr(shortcuts, "shortcuts_apply", lambda version=None: False)
    with shortcuts.drawing_shortcuts():
        assert Axis._get_ticklabel_bboxes is original
    assert not entered
    monkeypatch.undo()
    with shortcuts.drawing_shortcuts():
        assert Axis._get_ticklabel_bboxes is not original
    assert Axis._get_ticklabel_bboxes is original


def test_tick_label_anchors_at_once_are_matplotlibs_boxes():
    """Every tick label box of axes of every scale the report uses (log with unlabelled minor ticks,
    symlog, linear with an offset and rotated labels, categories, a twin), by ``_extents_at_once``
    (one transform call for the labels that share one) against matplotlib's own
    ``Text.get_window_extent``, label by label: the same numbers, to the bit."""
    import io

    import numpy as np
    from matplotlib.backends.backend_svg import RendererSVG
    from matplotlib.figure import Figure

    from labfric.report.shortcuts_text import _extents_at_once

    fig = Figure(figsize=(7.0, 5.0), dpi=72)
    (log, symlog), (linear, categories) = fig.subplots(2, 2)
    log.loglog(np.geomspace(2e-3, 4e-1, 9), np.geomspace(1e3, 1e9, 9))  # x: minor ticks, most unlabelled
    symlog.plot([-30.0, 0.0, 50.0], [-1e3, 1.0, 1e4])
    symlog.set_yscale("symlog", linthresh=1.0)
    symlog.twinx().plot([0.0, 1.0], [0.25, 0.75])
    linear.plot([0.0, 1.0, 2.0], [1e5 + 1.0, 1e5 + 2.0, 1e5 + 4.0])
    linear.tick_params(axis="x", labelrotation=35)
    categories.bar(["dry", "water", "water + soap"], [0.9, 0.5, 0.3])
    renderer = RendererSVG(7.0 * 72, 5.0 * 72, io.StringIO())
    fig.draw(renderer)
    compared = empty = 0
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            ticks = axis._update_ticks()
            for part in ("label1", "label2"):
                labels = [getattr(t, part) for t in ticks]
                labels = [label for label in labels if label.get_visible() and label.get_in_layout()]
                theirs = [label.get_window_extent(renderer).get_points() for label in labels]
                ours = [box.get_points() for box in _extents_at_once(labels, renderer)]
                assert len(ours) == len(theirs)
                for a, b in zip(ours, theirs):
                    np.testing.assert_array_equal(a, b)
                compared += len(labels)
                empty += sum(1 for label in labels if not label.get_text())
    assert compared >= 40 and empty >= 8, (compared, empty)  # labelled and unlabelled ticks both compared


def test_anchors_at_once_only_through_transforms_exact_point_by_point():
    """Log scales of base 10 and 2 and affine transforms batch; the natural logarithm (symlog, a
    base-e log scale: numpy may compute it by another path for another array) does not."""
    from matplotlib.figure import Figure

    from labfric.report.shortcuts_text import _pointwise_exact

    fig = Figure()
    ax = fig.subplots()
    ax.set_xscale("log")
    ax.set_yscale("log", base=2)
    tick = ax.xaxis.get_major_ticks()[0]
    assert _pointwise_exact(tick.label1.get_transform()) and _pointwise_exact(ax.transData)
    ax.set_yscale("symlog")
    assert not _pointwise_exact(ax.transData)
    ax.set_yscale("log", base=2.718281828459045)
    assert not _pointwise_exact(ax.transData)
    ax.set_xscale("linear")
    ax.set_yscale("linear")
    assert _pointwise_exact(ax.transData) and ax.transData.is_affine


def test_warm_matplotlib_parses_the_common_log_labels_under_the_drawings_keys(monkeypatch):
    """After ``warm_matplotlib`` (fresh shared caches: what the drawing workers inherit) report
    figures with log axes anywhere in 1e-16 .. 1e8 measure and draw their decade labels with no
    mathtext parse: the warm-up parsed them under the very keys the measuring and the drawing ask."""
    import labfric.report.figures as figures
    import labfric.report.page as page

    monkeypatch.setattr(page, "_WARM", [])
    monkeypatch.setattr(figures, "_SHARED_TEXT_TO_PATH", [])
    monkeypatch.setattr(figures, "_TEXT_EXTENTS", {})
    page.warm_matplotlib()
    parser = figures._SHARED_TEXT_TO_PATH[0].mathtext_parser
    parsed = []
    original = parser._parser.parse
    monkeypatch.setattr(parser._parser, "parse", lambda s, *a, **k: parsed.append(s) or original(s, *a, **k))
    for low in (-16, -9, -3, 4):
        fig, ax = figures.new_figure(4.0, 3.0)
        ax.loglog([10.0 ** low, 10.0 ** (low + 4)], [10.0 ** (low + 1), 10.0 ** (low + 4)], label="a line")
        ax.set_xlabel("sliding speed (m/s)")
        ax.legend()
        figures.to_svg(fig)
    assert not [s for s in parsed if "10^" in s], parsed
    assert len(page.COMMON_DECADES) == 25 and min(page.COMMON_DECADES) == -16


def test_anchors_at_once_stand_in_for_matplotlibs_method_only(monkeypatch):
    """With a wrapper of ``Axis._get_ticklabel_bboxes`` in place (a memo entered around a figure's
    drawing, a counter) the shortcut leaves it to get every call; over matplotlib's own it stands in."""
    from matplotlib.axis import Axis

    from labfric.report.shortcuts_text import _tick_label_anchors_at_once

    own = Axis._get_ticklabel_bboxes
    with _tick_label_anchors_at_once():
        assert Axis._get_ticklabel_bboxes is not own
    assert Axis._get_ticklabel_bboxes is own

    def wrapper(axis, ticks, renderer):
        return own(axis, ticks, renderer)

    monkeypatch.setattr(Axis, "_get_ticklabel_bboxes", wrapper)
    with _tick_label_anchors_at_once():
        assert Axis._get_ticklabel_bboxes is wrapper
