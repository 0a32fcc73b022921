"""Drawing shortcuts for the report's figures: the same SVG as matplotlib draws, at about half the cost.

A first report draws about a hundred figures, and matplotlib's cost there is not the data but the
ticks: every axis locates and formats its ticks about ten times per pass, makes five artists for
every tick from rcParams, deep-copies each tick's marker, makes ticks a decade beyond the view,
lays out the same tick label strings again for every figure, and draws each minor tick as a line
of its own. Each shortcut below is a context that replaces one matplotlib internal (matplotlib
3.11) while a report figure is measured or drawn, and restores it after; each says why its answer
is the one matplotlib would give. ``tests/report/test_figures_fast.py`` draws a busy figure with and
without them and compares the SVG the page holds.

Measured on the demo's first report (71 sections, 102 figures; the report redrawn from a finished
run with the fragment cache off): 39.2 million Python calls in one process before, 19.0 million
after (cProfile); with the two drawing workers, old and new code run in turns on the same busy
machine (load 9-10 on 2 cores), 27.1 -> 16.2 s CPU and 54.7 -> 32.7 s wall for report.html (0.60x).
The SVG the page holds is the same, but for the runs of minor ticks grouped under one style.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np


#: matplotlib releases whose internals the shortcuts were written and tested against; under any other
#: the report draws with matplotlib alone (slower, the same picture) rather than risk a wrong one
TESTED_MATPLOTLIB = ("3.11",)


def shortcuts_apply(version: str | None = None) -> bool:
    """True where the installed matplotlib is one the shortcuts were tested on."""
    import matplotlib

    version = matplotlib.__version__ if version is None else version
    return ".".join(version.split(".")[:2]) in TESTED_MATPLOTLIB


@contextmanager
def drawing_shortcuts():
    """Every shortcut of this module, for one measuring pass or one drawing of a figure (none under
    a matplotlib release they were not tested on)."""
    if not shortcuts_apply():
        yield
        return
    with _ticks_once_per_pass(), _minor_ticks_in_view(), _ticks_cloned(), _text_layouts_shared(), \
            _marker_copies_shallow(), _bare_ticks_drawn_together():
        yield


@contextmanager
def _replaced(owner, **attributes):
    """``owner``'s attributes (matplotlib methods) replaced for the context, the originals put back
    after it, also when a drawing fails."""
    originals = {name: getattr(owner, name) for name in attributes}
    for name, value in attributes.items():
        setattr(owner, name, value)
    try:
        yield
    finally:
        for name, value in originals.items():
            setattr(owner, name, value)


@contextmanager
def _ticks_once_per_pass():
    """Each axis' ticks located, formatted and measured once per state of the axis, not once per
    caller. matplotlib's ``Axis._update_ticks`` (locate the ticks, format their labels, move the
    Tick artists) runs about ten times per axis and pass: for the axis' own bounding box, its
    label's position, its siblings' label positions, its draw; and each time its tick labels are
    measured again. What it returns depends only on the view interval, the axes' box on the canvas
    (the transform and the tick space), the locators and formatters and the tick parameters, all in
    the key; the answers are forgotten when the context ends (a new pass of the layout, a new
    figure). The Tick artists hold what the last call set, which is what the same key sets again."""
    from matplotlib.axis import Axis

    original_update, original_boxes = Axis._update_ticks, Axis._get_ticklabel_bboxes
    memo: dict = {}

    def state(axis):
        return (tuple(axis.get_view_interval()), axis.axes.bbox.bounds, axis.axes.figure.dpi,
                axis.major.locator, axis.major.formatter, axis.minor.locator, axis.minor.formatter,
                repr(axis._major_tick_kw), repr(axis._minor_tick_kw), len(axis.majorTicks), len(axis.minorTicks))

    def update_ticks(axis):
        key = (id(axis), "ticks")
        found = memo.get(key)
        now = state(axis)
        if found is None or found[0] != now:
            ticks = original_update(axis)
            found = memo[key] = (state(axis), ticks)  # the state after: ticks it made are counted
        return list(found[1])

    def label_boxes(axis, ticks, renderer):
        key = (id(axis), "boxes", id(renderer))
        now = (state(axis), [id(t) for t in ticks])
        found = memo.get(key)
        if found is None or found[0] != now:
            found = memo[key] = (now, original_boxes(axis, ticks, renderer), renderer)
        return list(found[1][0]), list(found[1][1])

    with _replaced(Axis, _update_ticks=update_ticks, _get_ticklabel_bboxes=label_boxes):
        try:
            yield
        finally:
            memo.clear()


@contextmanager
def _minor_ticks_in_view():
    """Only the minor ticks inside the view get Tick artists. A log axis' minor locator answers for
    a decade below and two above the view (``LogLocator.tick_values``): 35 minor ticks per log
    axis of the demo, half of them never drawn, and a Tick (five artists) is the costliest thing a
    report makes. The ticks kept are the ones matplotlib draws, by its own test
    (``_interval_contains_close`` on the transformed view); done only where the minor labels do not
    depend on the other locations (a log formatter labels from the view interval, a null
    formatter not at all), so every label is the same."""
    from matplotlib import transforms
    from matplotlib.axis import Axis
    from matplotlib.ticker import LogFormatter, NullFormatter

    original = Axis.get_minorticklocs

    def minor_locs(axis):
        locs = original(axis)
        if len(locs) == 0 or not isinstance(axis.minor.formatter, (LogFormatter, NullFormatter)):
            return locs
        low, high = sorted(axis.get_view_interval())
        transform = axis.get_transform()
        interval = transform.transform([low, high])
        with np.errstate(all="ignore"):
            placed = transform.transform(np.asarray(locs, dtype=float))
        keep = [i for i, t in enumerate(placed) if np.isfinite(t) and transforms._interval_contains_close(interval, t)]
        return locs[keep] if len(keep) < len(locs) else locs

    with _replaced(Axis, get_minorticklocs=minor_locs):
        yield


def _clone_artist(artist):
    """A copy of a tick's line or label: its own callbacks, sticky edges, font and cached path; the
    transforms, markers and clip paths shared (matplotlib replaces them, never changes them in place)."""
    from matplotlib import cbook
    from matplotlib.text import Text

    clone = object.__new__(type(artist))
    state = artist.__dict__.copy()
    state["stale_callback"] = None
    state["_callbacks"] = cbook.CallbackRegistry(signals=["pchanged"])
    sticky = state.get("_sticky_edges")
    if sticky is not None:
        state["_sticky_edges"] = type(sticky)(list(sticky.x), list(sticky.y))
    if isinstance(artist, Text):
        state["_fontproperties"] = artist._fontproperties.copy()
        state["_renderer"] = None
    else:  # a Line2D: its data are replaced by the tick's position, its path made again from them
        state["_transformed_path"] = None
        state["_invalidx"] = state["_invalidy"] = True
    clone.__dict__ = state
    return clone


#: the parts of a Tick, each an artist of its own
_TICK_PARTS = ("tick1line", "tick2line", "gridline", "label1", "label2")


@contextmanager
def _ticks_cloned():
    """A new tick as a copy of the axis' first tick. matplotlib makes each tick from its parameters
    (five artists, each set up from rcParams and keywords: 1 ms) and then copies the first tick's
    properties onto it (``Axis._copy_tick_props``), so every tick of an axis ends as the first one
    at another position: that is made here directly, by copying the first tick's artists (a tenth of
    the cost; ticks were a quarter of a report's drawing). The axis then moves the tick and sets its
    label as for any tick."""
    from matplotlib.axis import Axis

    original_get, original_copy = Axis._get_tick, Axis._copy_tick_props

    def get_tick(axis, major):
        ticks = axis.__dict__.get("majorTicks" if major else "minorTicks")
        if not ticks:  # the first tick of its kind (or a lazy list being made): made by matplotlib
            return original_get(axis, major)
        first = ticks[0]
        tick = object.__new__(type(first))
        state = first.__dict__.copy()
        state["stale_callback"] = None
        state["_callbacks"] = type(first._callbacks)(signals=["pchanged"])
        for part in _TICK_PARTS:
            state[part] = _clone_artist(getattr(first, part))
        tick.__dict__ = state
        tick._labfric_copy_of = first
        return tick

    def copy_tick_props(axis, src, dest):
        if dest is not None and dest.__dict__.pop("_labfric_copy_of", None) is src:
            return  # a copy of src already
        original_copy(axis, src, dest)

    with _replaced(Axis, _get_tick=get_tick, _copy_tick_props=copy_tick_props):
        yield


def _bare(tick) -> bool:
    """A tick that draws only its mark: no grid line, no second mark, no label text (a minor tick of
    a log axis), as plain as matplotlib draws it (no id, filter, sketch or effects)."""
    line = tick.tick1line
    return (tick.get_visible() and tick.get_gid() is None and line.get_visible() and line.get_gid() is None
            and not tick.gridline.get_visible() and not tick.tick2line.get_visible()
            and not (tick.label1.get_visible() and tick.label1.get_text())
            and not (tick.label2.get_visible() and tick.label2.get_text())
            and line._sketch is None and not line._path_effects and line._agg_filter is None
            and not line._rasterized and line.clipbox is None and line._clippath is None)


def _same_mark(a, b) -> bool:
    """Whether two ticks' marks look alike (colours compared by their repr: one may be an array)."""
    la, lb = a.tick1line, b.tick1line

    def look(line) -> tuple:
        return (line.get_marker(), line.get_markersize(), line.get_markeredgewidth(), repr(line.get_markeredgecolor()),
                repr(line.get_markerfacecolor()), line.get_alpha(), line.get_zorder(), line.get_fillstyle())

    return type(a) is type(b) and la._transform is lb._transform and look(la) == look(lb)


def _find_runs(ticks: list, runs: dict) -> None:
    """Runs of two or more bare ticks alike, one after the other: the first tick's id -> the run,
    every other tick's id -> None."""
    run: list = []
    for tick in ticks + [None]:
        if tick is not None and _bare(tick) and (not run or _same_mark(run[0], tick)):
            run.append(tick)
            continue
        if len(run) > 1:
            runs[id(run[0])] = run
            runs.update((id(t), None) for t in run[1:])
        run = [tick] if tick is not None and _bare(tick) else []


@contextmanager
def _bare_ticks_drawn_together():
    """Ticks one after the other that draw only their mark (the minor ticks of a log axis, 2,187 of
    the demo's 3,797) drawn as one line of marks, the way matplotlib draws a line's markers: one
    ``draw_markers`` call instead of one per tick (each a Line2D draw: a third of a tick's cost).
    The SVG holds the same marks in the same order with the same style; only the empty groups around
    each tick, which ``compact_svg`` removes, are not written."""
    from matplotlib.axis import Axis, Tick

    original_axis_draw, original_tick_draw = Axis.draw, Tick.draw
    runs: dict = {}  # id of a run's first tick -> the run; id of another tick of a run -> None

    def axis_draw(axis, renderer, *args, **kwargs):
        if not axis.get_visible():
            return original_axis_draw(axis, renderer, *args, **kwargs)
        try:
            _find_runs(axis._update_ticks(), runs)  # what the draw below gets (the same answer, from the memo)
        except Exception:  # noqa: BLE001 (a tick this does not understand: every tick drawn alone)
            runs.clear()
        try:
            return original_axis_draw(axis, renderer, *args, **kwargs)
        finally:
            runs.clear()

    def tick_draw(tick, renderer, *args, **kwargs):
        if id(tick) not in runs:
            return original_tick_draw(tick, renderer, *args, **kwargs)
        run = runs[id(tick)]
        tick.stale = False
        if run is None:
            return None  # drawn with its run's first tick
        line = _clone_artist(run[0].tick1line)
        line.set_data(np.concatenate([t.tick1line.get_xdata() for t in run]),
                      np.concatenate([t.tick1line.get_ydata() for t in run]))
        renderer.open_group(tick.__name__, gid=None)
        line.draw(renderer)
        renderer.close_group(tick.__name__)
        return None

    with _replaced(Axis, draw=axis_draw), _replaced(Tick, draw=tick_draw):
        try:
            yield
        finally:
            runs.clear()


@contextmanager
def _marker_copies_shallow():
    """A marker copied from another marker without a deep copy. Every new tick copies the first
    tick's five artists (``Line2D.update_from``), and each copy of a Line2D's marker deep-copies the
    marker's paths and transforms: 740,000 calls of ``copy.deepcopy`` for a report, a tenth of its
    drawing. A marker's paths and transforms are never changed in place once made (``_recache``
    makes new ones), except a user transform by ``scaled``/``rotated``: a marker with one is still
    deep-copied. The copy's marker function is its own (a bound method of the original would set
    the original's attributes when the copy is recached)."""
    from matplotlib.markers import MarkerStyle

    original = MarkerStyle._set_marker

    def set_marker(marker_style, marker):
        if isinstance(marker, MarkerStyle) and marker._user_transform is None:
            marker_style.__dict__ = dict(marker.__dict__)
            function = marker.__dict__.get("_marker_function")
            if getattr(function, "__self__", None) is marker:
                marker_style._marker_function = getattr(marker_style, function.__name__)
            return
        original(marker_style, marker)

    with _replaced(MarkerStyle, _set_marker=set_marker):
        yield


#: text layouts (line metrics, box relative to the text's anchor) by everything they depend on
_TEXT_LAYOUTS: dict = {}


@contextmanager
def _text_layouts_shared():
    """A text's layout (``Text._get_layout``: its lines' extents and its box about its anchor) is
    the same for the same string, font, rotation, alignment, line spacing and resolution: computed
    once per process instead of once per tick label per pass (a tenth of a report's drawing). Texts
    that wrap (their width depends on the figure) or whose rotation follows their transform, and
    TeX, are laid out by matplotlib as before."""
    from matplotlib.text import Text

    original = Text._get_layout

    def layout(text, renderer):
        if text.get_wrap() or text.get_usetex() or getattr(text, "_transform_rotates_text", False) \
                or type(text).__name__ not in ("Text", "Annotation"):
            return original(text, renderer)
        key = (text.get_text(), text._fontproperties.copy(), text.get_rotation(), text.get_rotation_mode(),
               text._horizontalalignment, text._verticalalignment, text._get_multialignment(), text._linespacing,
               text.get_figure(root=True).dpi, type(renderer))
        found = _TEXT_LAYOUTS.get(key)
        if found is None:
            found = _TEXT_LAYOUTS[key] = original(text, renderer)
        return found

    with _replaced(Text, _get_layout=layout):
        yield
