"""The ticks of an axis the layout moved, reused where the axis locates them as before
(``shortcuts._located_as_before`` in ``_ticks_once_per_pass``): the truth is matplotlib drawing the
same figure alone, byte for byte, under two styles; and a move that changes the locations is refused.
"""

from __future__ import annotations

import io

import pytest

#: matplotlib's default style, and another one (other tick label sizes, inward ticks, a dashed grid)
STYLES = [{}, {"font.size": 9.0, "xtick.labelsize": 7.0, "ytick.direction": "in", "grid.linestyle": "--"}]


def _moved_figure():
    """Axes the layout moves and resizes: a log axis, a linear one, a shared x whose formatter
    writes an offset (its ticks near 10,000: "+1e4"), a grid, a legend and a note at the top."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 9.0))  # tall: its y axes fit nine ticks or more before and after the move
    axes = fig.subplots(2, 2, sharex="col")
    x = np.geomspace(1e-3, 10.0, 30)
    axes[0, 0].plot(x, np.sqrt(x), "o-", ms=3, label="a line")
    axes[1, 0].plot(x, x ** 0.3)
    axes[0, 0].set_xscale("log")
    axes[0, 0].set_yscale("log")
    axes[0, 0].legend(fontsize=7)
    near = 10_000.0 + np.linspace(0.0, 0.01, 12)
    axes[0, 1].plot(near, np.cos(near * 300.0))
    axes[1, 1].plot(near, np.sin(near * 300.0))
    axes[1, 1].grid(True)
    for ax in axes.flat:
        ax.set_ylabel("friction coefficient (-)")
    axes[1, 0].set_xlabel("sliding speed (m/s)")
    fig.text(0.5, 0.99, "a note on the figure", ha="center", va="top")  # the layout measures the whole figure
    return fig


def _drawn(style, context) -> str:
    """The figure laid out as ``to_svg`` lays it out (``_fixed_layout``) and saved, inside ``context``."""
    import matplotlib

    from labfric.report.figures import _fixed_layout

    fig = _moved_figure()
    buf = io.StringIO()
    with matplotlib.rc_context({**style, "svg.fonttype": "none", "svg.hashsalt": "t"}), context:
        _fixed_layout(fig)
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


@pytest.mark.parametrize("style", STYLES)
def test_ticks_of_a_moved_axis_reused_change_no_byte(style, monkeypatch):
    """matplotlib alone against the ticks remembered per pass with the moved axes' ticks reused: the
    same SVG byte for byte (the offset text "+1e4" of the shared axes included), and the reuse was
    taken, for the log and the linear axes."""
    from contextlib import nullcontext

    from labfric.report import shortcuts

    reused = []
    original = shortcuts._located_as_before

    def counted(axis, located, *spaces):
        same = original(axis, located, *spaces)
        reused.append((axis.get_scale(), same))
        return same

    monkeypatch.setattr(shortcuts, "_located_as_before", counted)
    plain = _drawn(style, nullcontext())
    assert "1e4" in plain or "10^{4}" in plain or "10000" in plain  # the offset is drawn
    assert _drawn(style, shortcuts._ticks_once_per_pass()) == plain
    assert {scale for scale, same in reused if same} == {"log", "linear"}
    monkeypatch.setattr(shortcuts, "_located_as_before", lambda axis, located, *spaces: False)  # the shortcut off
    assert _drawn(style, shortcuts._ticks_once_per_pass()) == plain


def test_a_move_that_changes_the_locations_is_refused():
    """matplotlib's MaxNLocator asks the axis how many ticks fit: on an axis 1.5 inches long it places
    fewer ticks than on one 8 inches long (its own answer, asked of it here); ticks located on the
    short axis are not reused on the long one, and are on an axis as long as before."""
    from matplotlib.figure import Figure

    from labfric.report import shortcuts

    fig = Figure(figsize=(1.5, 2.0), dpi=72)
    ax = fig.subplots()
    ax.set_xlim(0.0, 10.0)
    with shortcuts._ticks_once_per_pass():
        located: dict = {}
        with shortcuts._locations_noted(ax.xaxis, located):
            ax.xaxis._update_ticks()
        short = located["major"]
        assert shortcuts._located_as_before(ax.xaxis, located)  # not moved: the same locations
        fig.set_size_inches(8.0, 2.0)
        long = ax.xaxis.get_majorticklocs()
        assert len(long) > len(short)  # matplotlib's own answer: more ticks fit
        assert not shortcuts._located_as_before(ax.xaxis, located)


def test_minus_zero_is_not_zero():
    """Locations compared bit for bit: a formatter may write -0.0 as "−0" and 0.0 as "0"."""
    from labfric.report.shortcuts import _same_numbers

    assert _same_numbers([0.0, 1.0], [0.0, 1.0])
    assert not _same_numbers([-0.0, 1.0], [0.0, 1.0])
    assert not _same_numbers([1.0, 2.0], [1.0, 2.0, 3.0])
    assert not _same_numbers([1, 2], [1.0, 2.0])


@pytest.mark.parametrize("scale", ["linear", "log"])
def test_what_a_locator_asks_of_the_tick_space_decides_its_locations(scale):
    """``_space_asked`` against matplotlib's own locators: an axis stretched from 1 to 12 inches
    (its tick space from about 1 to 40): wherever two lengths ask the same of the major and the minor
    locator, matplotlib places the ticks at the same numbers, bit for bit; and lengths of different
    tick space that ask the same were there to be compared. A locator of another axis (a shared
    one) is not answered for."""
    import numpy as np
    from matplotlib.figure import Figure
    from matplotlib.ticker import AutoMinorLocator

    from labfric.report.shortcuts import _same_numbers, _space_asked

    fig = Figure(figsize=(1.0, 2.0), dpi=72)
    ax = fig.subplots()
    ax.set_xscale(scale)
    ax.set_xlim(*((2e-3, 40.0) if scale == "log" else (-0.7, 13.3)))
    if scale == "linear":
        ax.xaxis.set_minor_locator(AutoMinorLocator())
    seen = []
    for width in np.linspace(1.0, 12.0, 23):
        fig.set_size_inches(width, 2.0)
        space = ax.xaxis.get_tick_space()
        asked = (_space_asked(ax.xaxis, ax.xaxis.major.locator, space),
                 _space_asked(ax.xaxis, ax.xaxis.minor.locator, space))
        assert None not in asked
        seen.append((space, asked, ax.xaxis.get_majorticklocs(), ax.xaxis.get_minorticklocs()))
    pairs = [(a, b) for i, a in enumerate(seen) for b in seen[i + 1:] if a[1] == b[1]]
    assert any(a[0] != b[0] for a, b in pairs)  # different spaces that ask the same
    for a, b in pairs:
        assert _same_numbers(a[2], b[2]) and _same_numbers(a[3], b[3]), (a[0], b[0])
    assert len({s[1] for s in seen}) > 1  # and some lengths asked otherwise

    other = Figure().subplots().xaxis
    assert _space_asked(other, ax.xaxis.major.locator, 5) is None  # the locator asks its own axis
