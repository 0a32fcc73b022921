"""Drawing shortcuts for the report's figures: the same SVG as matplotlib draws, at about half the cost.

A first report draws about a hundred figures, and matplotlib's cost there is not the data but the
ticks: every axis locates and formats its ticks about ten times per pass, makes five artists for
every tick from rcParams, deep-copies each tick's marker, makes ticks a decade beyond the view,
lays out the same tick label strings again for every figure, and draws each tick's grid line and
mark as a line of its own. Each shortcut below is a context that replaces one matplotlib internal (matplotlib
3.11) while a report figure is measured or drawn, and restores it after; each says why its answer
is the one matplotlib would give. ``tests/report/test_figures_fast.py`` draws a busy figure with and
without them and compares what the SVG renderer is asked to draw (every segment, mark and text).

Measured on the demo's first report (71 sections, 102 figures; the report redrawn from a finished
run with the fragment cache off): 39.2 million Python calls in one process before, 19.0 million
after (cProfile); with the two drawing workers, old and new code run in turns on the same busy
machine (load 9-10 on 2 cores), 27.1 -> 16.2 s CPU and 54.7 -> 32.7 s wall for report.html (0.60x).
The SVG the page holds is the same, but for the runs of minor ticks grouped under one style.
Drawing every tick of an axis as a run (grid lines as one path, marks as one line of marks; before,
only the bare minor ticks): 11.4 -> 9.3 s CPU for the demo's 103 figures drawn in one process (load 3 on
2 cores), the page 1.76 -> 1.60 MB.
First ticks copied from templates while the sections build their figures (``building_shortcuts``),
tick parts' registries made directly, font entries read once per font, box unions at once: the
demo's 98 figures drawn in one process (``python -m labfric.report.drawing_cost``, old and new code
in turns, best of 3, load about 1 on 2 cores) 8.38 -> 7.27 s CPU, the same HTML byte for byte.
Ticks of an axis the layout moved reused where its locators place them as before (``_located_as_before``):
of the demo's 439 tick computations for 272 axes, 167 came from the layout moving the axes (a new
tick space), 13 are left (their locations do change); 10.74 -> 10.52 million Python calls, and
``drawing_cost`` as the workers draw (best of 5 in turns, load about 1) 5.67 -> 5.16 s CPU (medians
6.25 -> 5.90), the 100 SVGs of the page the same byte for byte.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager

import numpy as np

from labfric.report.replacing import replaced as _replaced
from labfric.report.shortcuts_svg import renderer_kind as _measurer
from labfric.report.shortcuts_svg import svg_writing_shortcuts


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
    from labfric.report.shortcuts_text import text_shortcuts  # entered first: the text side's, under these
    with text_shortcuts(), _ticks_once_per_pass(), _minor_ticks_in_view(), _ticks_cloned(), _text_layouts_shared(), \
            _marker_copies_shallow(), _ticks_drawn_together(), _legend_placed_once_per_pass(), \
            _font_entries_shared(), _box_unions_at_once(), \
            svg_writing_shortcuts():
        yield


@contextmanager
def _ticks_once_per_pass():
    """Each axis' ticks located, formatted and measured once per state of the axis, not once per
    caller. matplotlib's ``Axis._update_ticks`` (locate the ticks, format their labels, move the
    Tick artists) runs about ten times per axis and pass: for the axis' own bounding box, its
    label's position, its siblings' label positions, its draw; and each time its tick labels are
    measured again. What it returns depends only on the view interval, the tick space (how many
    labels fit along the axis, from the axes' size: matplotlib's locators ask it for the number of
    ticks), the locators and formatters and the tick parameters, all in the key; the label boxes on
    the canvas also on the axes' box. The answers are forgotten when the context ends (``to_svg``
    holds one context over the measuring pass and the drawing of one figure). The Tick artists hold
    what the last call set, which is what the same key sets again."""
    from matplotlib.axis import Axis

    original_update, original_boxes = Axis._update_ticks, Axis._get_ticklabel_bboxes
    memo: dict = {}
    # inside another of these contexts (a test's, around to_svg's) the ticks of a moved axis are
    # reused by the outer one only: an inner reuse would not reach the outer's memo
    nested = original_update.__qualname__.startswith("_ticks_once_per_pass.")

    def tick_space(axis):
        # asked once per box of the axes (it transforms the box and looks up the label size)
        key = (id(axis), "space", axis.axes.bbox.bounds, axis.axes.figure.dpi, repr(axis._major_tick_kw))
        found = memo.get(key)
        if found is None:
            found = memo[key] = axis.get_tick_space()
        return found

    def state(axis):
        # the axes' box enters through the tick space alone (how many labels fit along the axis: what
        # matplotlib's locators ask of it), so the ticks of the measuring pass serve the drawing too
        # when the layout moved the axes without changing that
        return (tuple(axis.get_view_interval()), tick_space(axis), axis.axes.figure.dpi,
                axis.major.locator, axis.major.formatter, axis.minor.locator, axis.minor.formatter,
                repr(axis._major_tick_kw), repr(axis._minor_tick_kw), len(axis.majorTicks), len(axis.minorTicks))

    def update_ticks(axis):
        key = (id(axis), "ticks")
        found = memo.get(key)
        now = state(axis)
        if not nested and found is not None and found[0] != now and _moved_only(found[0], now) \
                and _located_as_before(axis, found[2], (found[0][1], now[1])):
            found = memo[key] = (now, found[1], found[2])
        if found is None or found[0] != now:
            located: dict = {}
            with _locations_noted(axis, located):
                ticks = original_update(axis)
            found = memo[key] = (state(axis), ticks, located)  # the state after: ticks it made are counted
        return list(found[1])

    def label_boxes(axis, ticks, renderer):
        # the boxes lie where the axes is: its box is in the key; they are measured alike by every
        # renderer of a kind (the drawing's reuses those the layout's check measured)
        key = (id(axis), "boxes", _measurer(renderer))
        now = (state(axis), axis.axes.bbox.bounds, [id(t) for t in ticks])
        found = memo.get(key)
        if found is None or found[0] != now:
            found = memo[key] = (now, original_boxes(axis, ticks, renderer), renderer)
        return list(found[1][0]), list(found[1][1])

    with _replaced(Axis, _update_ticks=update_ticks, _get_ticklabel_bboxes=label_boxes):
        try:
            yield
        finally:
            memo.clear()


def _moved_only(before: tuple, now: tuple) -> bool:
    """Two states of ``_ticks_once_per_pass`` that differ in the tick space alone (the layout moved
    or resized the axes), the view, tickers, tick parameters and numbers of ticks the same."""
    return before[0] == now[0] and before[2:] == now[2:]


@contextmanager
def _locations_noted(axis, located: dict):
    """``axis``' tick locations noted in ``located`` ("major", "minor": those matplotlib's
    ``Axis._update_ticks`` asks for, the groups it draws) as it asks for them, located once. Nested
    (a context of ``_ticks_once_per_pass`` inside another: the inner call is the outer's original)
    each level notes them: the inner asks the outer's."""
    from matplotlib.axis import Axis

    names = ("get_majorticklocs", "get_minorticklocs")
    before = {name: axis.__dict__.get(name) for name in names}

    def noted(group, name):
        def locate():
            if group not in located:
                outer = before[name]
                located[group] = outer() if outer is not None else getattr(Axis, name)(axis)
            return located[group]
        return locate

    # this axis only, for the one call
    axis.get_majorticklocs, axis.get_minorticklocs = noted("major", names[0]), noted("minor", names[1])
    try:
        yield
    finally:
        for name, value in before.items():
            if value is None:
                axis.__dict__.pop(name, None)
            else:
                axis.__dict__[name] = value


def _same_numbers(a, b) -> bool:
    """The same numbers bit for bit (so -0.0 is not 0.0: a formatter may write them apart)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def _space_asked(axis, locator, space: int):
    """What ``locator`` of ``axis`` takes from the axis' tick space ``space`` (how many labels fit
    along it), for the locators the report's figures use, from matplotlib 3.11's ``ticker``: a
    MaxNLocator (AutoLocator) with ``nbins="auto"`` asks ``clip(space, max(1, min_n_ticks - 1), 9)``
    (``_raw_ticks``), a LogLocator with ``numticks="auto"`` ``clip(space, 2, 9)`` (``tick_values``),
    an AutoMinorLocator divides the major ticks (what the major locator asks); with fixed numbers,
    fixed or no locations, nothing. None for any other locator, or one that would ask another axis
    (a locator shared by a ``sharex`` asks the axis it was last set on): the locations are then found
    again and compared."""
    from matplotlib import ticker

    kind = type(locator)
    if kind in (ticker.NullLocator, ticker.FixedLocator):
        return ()
    if getattr(locator, "axis", None) is not axis:
        return None
    if kind in (ticker.MaxNLocator, ticker.AutoLocator):
        return () if locator._nbins != "auto" else ("bins", int(np.clip(space, max(1, locator._min_n_ticks - 1), 9)))
    if kind is ticker.LogLocator:
        return () if locator.numticks != "auto" else ("ticks", int(np.clip(space, 2, 9)))
    if kind is ticker.AutoMinorLocator and axis.major.locator is not locator:
        return _space_asked(axis, axis.major.locator, space)
    return None


def _located_as_before(axis, located: dict, spaces: tuple[int, int] | None = None) -> bool:
    """Whether ``axis``, moved by the layout, locates its ticks where its last ``_update_ticks`` did
    (``located``): then that call's Tick artists are already what a new call would make of them.
    Of all ``_update_ticks`` computes, only the locations can depend on where the axes is: a
    locator asks the axis' length for how many ticks fit (``get_tick_space``, e.g. MaxNLocator's and
    LogLocator's "auto"); the labels are the formatter's of the locations and the view interval
    (ScalarFormatter's offset, LogFormatter's labelled decades), the ticks' positions are the
    locations in data space, and which ticks are drawn is decided in the scale's coordinates
    (``Axis.get_transform``, not the axes' box). With ``spaces`` (the tick space then and now),
    locators that ask the same of both (``_space_asked``) are not asked again; the others' locations
    are found again and compared bit for bit. The formatters are set to these locations again, as
    ``format_ticks`` would (a formatter shared by the axes of a ``sharex`` may have formatted the
    other axis' ticks since): the offset text drawn after reads their state."""
    from matplotlib.axis import Axis

    now = {}
    for group, locate in (("major", Axis.get_majorticklocs), ("minor", Axis.get_minorticklocs)):
        if group in located:
            locator = (axis.major if group == "major" else axis.minor).locator
            asked = None if spaces is None else [_space_asked(axis, locator, space) for space in spaces]
            if asked is not None and asked[0] is not None and asked[0] == asked[1]:
                now[group] = located[group]  # the same question of the same view: the same answer
                continue
            now[group] = locate(axis)
            if not _same_numbers(now[group], located[group]):
                return False
    for group, ticker in (("major", axis.major), ("minor", axis.minor)):
        if group in now:
            ticker.formatter.set_locs(now[group])
    return True


@contextmanager
def _legend_placed_once_per_pass():
    """A legend placed by ``loc="best"`` found once per geometry, not once per caller: matplotlib
    tries each of its nine places against every line and patch of the axes each time the legend's
    offset is asked for (four times a figure: the layout's boxes, the check that nothing is cut, the
    drawing, its frame). The answer depends on the legend's size, the box it is anchored to, the axes'
    box and view and the resolution, all in the key, and on what the axes holds, which does not change
    while a figure is measured or drawn. The renderer enters through its kind (what measures the
    axes' texts: the SVG renderer of the measuring pass, or the one savefig wraps in a
    ``MixedModeRenderer``, which hands every call to it) and its scale of points (the legend's pad),
    so the place found for the layout's check serves the drawing too (it was found again there,
    the renderer being another object of the same kind)."""
    from matplotlib.legend import Legend

    original = Legend._find_best_position
    memo: dict = {}

    def find_best(legend, width, height, renderer):
        axes = legend.axes
        key = (id(legend), width, height, _measurer(renderer), renderer.points_to_pixels(legend._fontsize),
               tuple(legend.get_bbox_to_anchor().bounds), tuple(axes.bbox.bounds), tuple(axes.viewLim.bounds),
               legend.get_figure(root=True).dpi)
        found = memo.get(key)
        if found is None:
            found = memo[key] = (original(legend, width, height, renderer), legend)  # the legend kept: ids unique
        return found[0]

    with _replaced(Legend, _find_best_position=find_best):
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


def _empty_callbacks(like):
    """A new, empty event registry of the kind ``like`` is, accepting only "pchanged" (what every
    artist's registry is made as), with ``like``'s exception handler; anything but such a registry
    gives matplotlib's default one. Made by matplotlib's own constructor: a registry assembled by
    hand (its containers set directly, as this did before) took 1.9 us and 8 tracked objects, the
    constructor takes 1.2 us and 6 (a tick's five parts each need one: 26,000 for the demo)."""
    registry = sys.modules["matplotlib.cbook"].CallbackRegistry  # imported: ``like`` is matplotlib's
    if type(like) is not registry or like.callbacks or like._signals != ["pchanged"]:
        return registry(signals=["pchanged"])
    return registry(like.exception_handler, signals=["pchanged"])


def _clone_artist(artist):
    """A copy of a tick's line or label: its own callbacks, sticky edges, font and cached path; the
    transforms, markers and clip paths shared (matplotlib replaces them, never changes them in place)."""
    from matplotlib.text import Text

    clone = object.__new__(type(artist))
    state = artist.__dict__.copy()
    state["stale_callback"] = None
    state["_callbacks"] = _empty_callbacks(artist._callbacks)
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
        state["_callbacks"] = _empty_callbacks(first._callbacks)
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


def _plain_line(line) -> bool:
    """A tick's line as plain as matplotlib draws it: no id, url, filter, sketch, effects or rasterizing."""
    return (line.get_gid() is None and line.get_url() is None and line._sketch is None and not line._path_effects
            and line._agg_filter is None and not line._rasterized)


def _plain(tick) -> bool:
    """A tick whose lines can be drawn together with its neighbours': visible, no id or filter, its
    marks unclipped marks alone (no line through them), its grid line, where drawn, solid, without
    markers and clipped (if at all) by a box or a patch (the axes' background)."""
    if not tick.get_visible() or tick.get_gid() is not None or tick.get_rasterized() or tick.get_agg_filter():
        return False
    for mark in (tick.tick1line, tick.tick2line):
        if mark.get_visible() and not (_plain_line(mark) and mark.clipbox is None and mark._clippath is None
                                       and mark.get_linestyle() == "None" and mark.get_markevery() is None):
            return False
    grid = tick.gridline
    if grid.get_visible():
        clip = grid._clippath
        if not (_plain_line(grid) and not grid.is_dashed() and not grid._marker and grid.get_drawstyle() == "default"
                and (clip is None or hasattr(clip, "_patch"))):
            return False
    return True


def _mark_look(line) -> tuple:
    """What a mark's drawing depends on besides its position (colours by their repr: one may be an array)."""
    return (line.get_visible(), line._transform, line.get_marker(), line.get_markersize(), line.get_markeredgewidth(),
            repr(line.get_markeredgecolor()), repr(line.get_markerfacecolor()), line.get_alpha(), line.get_zorder(),
            line.get_fillstyle(), line.get_antialiased())


def _grid_look(line) -> tuple:
    """What a grid line's drawing depends on besides its position, its clip compared by value (each
    tick holds a clip of its own made from the same axes background)."""
    if not line.get_visible():
        return (False,)
    box = line.clipbox
    clip = line._clippath
    return (True, line._transform, repr(line.get_color()), line.get_linewidth(), line.get_alpha(), line.get_zorder(),
            line.get_solid_capstyle(), line.get_solid_joinstyle(), line.get_antialiased(), line.get_clip_on(),
            None if box is None else tuple(box.bounds), None if clip is None else id(clip._patch))


def _same_look(a, b) -> bool:
    """Whether two ticks' lines look alike: the same marks and the same grid line at other positions."""
    return (type(a) is type(b) and _mark_look(a.tick1line) == _mark_look(b.tick1line)
            and _mark_look(a.tick2line) == _mark_look(b.tick2line) and _grid_look(a.gridline) == _grid_look(b.gridline))


def _find_runs(ticks: list, runs: dict) -> None:
    """Runs of two or more plain ticks alike, one after the other: the first tick's id -> the run,
    every other tick's id -> None."""
    run: list = []
    for tick in ticks + [None]:
        if tick is not None and _plain(tick) and (not run or _same_look(run[0], tick)):
            run.append(tick)
            continue
        if len(run) > 1:
            runs[id(run[0])] = run
            runs.update((id(t), None) for t in run[1:])
        run = [tick] if tick is not None and _plain(tick) else []


def _points(lines: list, gap: bool) -> tuple:
    """The x and y data of several lines as one line's (each broadcast as Line2D does; with ``gap``,
    a NaN between two lines, where the path lifts the pen: a move, no segment)."""
    xs, ys = [], []
    for line in lines:
        x, y = np.broadcast_arrays(np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float))
        if gap and xs:
            xs.append(np.array([np.nan]))
            ys.append(np.array([np.nan]))
        xs.append(x.ravel())
        ys.append(y.ravel())
    return np.concatenate(xs), np.concatenate(ys)


def _draw_run(run: list, renderer) -> None:
    """A run of ticks alike: their grid lines as one path (each line a subpath of its own, the
    same segments), their marks as one line of marks (one ``draw_markers`` call, the same marks),
    then their labels one by one in their order."""
    first = run[0]
    for part, gap in (("gridline", True), ("tick1line", False), ("tick2line", False)):
        if not getattr(first, part).get_visible():
            continue
        line = _clone_artist(getattr(first, part))
        line.set_data(*_points([getattr(t, part) for t in run], gap))
        line.recache()
        # matplotlib simplifies a path of 128 points or more; one grid line (two points) never is
        line._path.should_simplify = False
        line.draw(renderer)
    for tick in run:
        tick.label1.draw(renderer)
        tick.label2.draw(renderer)


@contextmanager
def _ticks_drawn_together():
    """Ticks one after the other whose lines look alike (every tick of an axis, as a rule) drawn as a
    run: the grid lines of the run as one path, its marks as one line of marks, the way matplotlib
    draws a line's markers, then the labels. matplotlib draws each tick on its own, a grid line, a
    mark and a label, each a Line2D or Text draw (ticks were half of a figure's drawing). The SVG
    holds the same segments, marks and labels with the same styles; within a run the grid lines come
    before the marks and the marks before the labels (they do not overlap: grid lines inside the axes,
    marks on its edge, labels outside), and the empty groups around each tick, which ``compact_svg``
    removes, are not written."""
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
        renderer.open_group(tick.__name__, gid=None)
        _draw_run(run, renderer)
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
    TeX, are laid out by matplotlib as before. The renderer enters by the kind that measures
    (``_measurer``): savefig's wrapper measures as the layout's SVG renderer does, so the texts the
    layout measured are not laid out again for the drawing (the demo's layouts 1,133 -> 568)."""
    from matplotlib.text import Text

    original = Text._get_layout

    def layout(text, renderer):
        if text.get_wrap() or text.get_usetex() or getattr(text, "_transform_rotates_text", False) \
                or type(text).__name__ not in ("Text", "Annotation"):
            return original(text, renderer)
        key = (text.get_text(), text._fontproperties.copy(), text.get_rotation(), text.get_rotation_mode(),
               text._horizontalalignment, text._verticalalignment, text._get_multialignment(), text._linespacing,
               text.get_figure(root=True).dpi, _measurer(renderer))
        found = _TEXT_LAYOUTS.get(key)
        if found is None:
            found = _TEXT_LAYOUTS[key] = original(text, renderer)
        return found

    with _replaced(Text, _get_layout=layout):
        yield


@contextmanager
def _font_entries_shared():
    """A font's entry (``font_manager.ttfFontProperty``: its family name, style, weight and stretch,
    read from the font file's tables) read once per font object, not once per glyph: the SVG writer
    asks for it for every character of every mathtext label ("$10^{-4}$": 5 characters), 1,600 times
    a report, each reading the font's name tables again. The entry depends only on the font's file
    and face, which an ``FT2Font`` object never changes (the size it is set to is not part of it);
    the object is kept with its entry, so its id is not reused while the context holds."""
    from matplotlib import font_manager

    original = font_manager.ttfFontProperty
    memo: dict = {}

    def entry(font):
        found = memo.get(id(font))
        if found is None:
            found = memo[id(font)] = (original(font), font)
        return found[0]

    with _replaced(font_manager, ttfFontProperty=entry):
        try:
            yield
        finally:
            memo.clear()


@contextmanager
def building_shortcuts():
    """The shortcuts for building a report's figures (a plugin's report hook making its axes), for
    one section (none under a matplotlib release they were not tested on): an axis' first tick
    copied from the first tick matplotlib made for an axis like it."""
    if not shortcuts_apply():
        yield
        return
    with _first_ticks_from_templates():
        yield


#: pristine copies of first ticks as matplotlib made them: (tick class, major, tick keywords) ->
#: [(rcParams when made, the copy)], the copy holding no axes and no figure
_TICK_TEMPLATES: dict = {}


def _rc_now():
    import copy

    import matplotlib

    # the lists (font families) copied: changed in place, they would change the snapshot too; other
    # values as they are (the backend's sentinel compares by identity)
    return {key: copy.deepcopy(value) if isinstance(value, (list, dict)) else value
            for key, value in dict.items(matplotlib.rcParams)}


def _tick_template(tick):
    """A copy of a tick just made, with its own parts, belonging to no axes and no figure."""
    template = object.__new__(type(tick))
    state = tick.__dict__.copy()
    state.update(stale_callback=None, _axes=None, _parent_figure=None, _callbacks=None)
    for part in _TICK_PARTS:
        artist = _clone_artist(getattr(tick, part))
        artist._parent_figure = None
        state[part] = artist
    template.__dict__ = state
    return template


@contextmanager
def _first_ticks_from_templates():
    """An axis' first major and first minor tick copied from a template instead of made from its
    parameters (a tick is five artists set up from rcParams and keywords, 1 ms; every axis makes
    two when its axes is created: 0.5 s of a report's CPU). The template is a copy of a first tick
    matplotlib made, taken as it left ``Tick.__init__``, for the same tick class, major or minor,
    tick keywords and rcParams (compared whole, so a style in a ``rc_context`` makes its own). What
    ``Tick.__init__`` ties to its axes is then done as it does it: the tick's axes and figure, the
    parts' figure, and the transforms ``XTick``/``YTick.__init__`` set (with the same data). Only
    matplotlib's own ``XTick`` and ``YTick`` on a plain ``Axes``; anything else is made by
    matplotlib. The templates are kept for the process (forked drawing workers inherit them)."""
    import matplotlib
    from matplotlib import artist as martist
    from matplotlib import cbook
    from matplotlib.axes import Axes
    from matplotlib.axis import Axis, XTick, YTick

    original = Axis._get_tick

    def get_tick(axis, major):
        kind = axis._tick_class
        if kind not in (XTick, YTick) or type(axis.axes) is not Axes or axis.__dict__.get(
                "majorTicks" if major else "minorTicks"):
            return original(axis, major)
        keywords = axis._major_tick_kw if major else axis._minor_tick_kw
        key = (kind, major, repr(keywords))
        for made_under, template in _TICK_TEMPLATES.get(key, ()):
            # dict's own comparison reads the values as stored (RcParams' item access, which
            # validates and warns, would be 330 calls a tick)
            if dict.__eq__(matplotlib.rcParams, made_under) is True:
                return _tick_from(template, axis.axes)
        tick = original(axis, major)
        _TICK_TEMPLATES.setdefault(key, []).append((_rc_now(), _tick_template(tick)))
        return tick

    def _tick_from(template, axes):
        tick = object.__new__(type(template))
        state = template.__dict__.copy()
        figure = axes.get_figure(root=False)
        # as Artist.__init__ and the axes setter leave a tick: its own registry, its axes' callback
        state.update(_callbacks=cbook.CallbackRegistry(signals=["pchanged"]), _axes=axes,
                     stale_callback=martist._stale_axes_callback, _parent_figure=figure)
        for part in _TICK_PARTS:
            artist = _clone_artist(getattr(template, part))
            artist._parent_figure = figure
            state[part] = artist
        tick.__dict__ = state
        # what XTick/YTick.__init__ set with Artist.set(...), by the same setters in the same order
        # (set() adds alias lookups and one "pchanged" announcement nobody listens to yet)
        if type(tick) is XTick:
            transform, (x2, y2) = axes.get_xaxis_transform, (0, 1)
            grid = ([0, 0], [0, 1])
        else:
            transform, (x2, y2) = axes.get_yaxis_transform, (1, 0)
            grid = ([0, 1], [0, 0])
        for line, data, which in ((tick.tick1line, ([0], [0]), "tick1"), (tick.tick2line, ([x2], [y2]), "tick2"),
                                  (tick.gridline, grid, "grid")):
            line.set_data(*data)
            line.set_transform(transform(which))
        for label, (x, y), (text_transform, va, ha) in ((tick.label1, (0, 0), tick._get_text1_transform()),
                                                          (tick.label2, (x2, y2), tick._get_text2_transform())):
            label.set_x(x)
            label.set_y(y)
            label.set_verticalalignment(va)
            label.set_horizontalalignment(ha)
            label.set_transform(text_transform)
        return tick

    with _replaced(Axis, _get_tick=get_tick):
        yield


@contextmanager
def _box_unions_at_once():
    """The union of boxes (``Bbox.union``: the tick labels of an axis, the parts of an axes' tight
    box) from all their corners at once: matplotlib asks each box four times for its points
    (``xmin``, ``xmax``, ``ymin``, ``ymax``, each a numpy reduction over them), 23,000 times each for a
    report. The edges are the least and greatest of the same coordinates, which no order of taking
    them changes (a NaN in any box gives NaN, as before)."""
    from matplotlib.transforms import Bbox, BboxBase

    original = vars(BboxBase)["union"]  # a staticmethod of the base class, put back as it was

    def union(bboxes):
        if not len(bboxes):
            return original.__func__(bboxes)  # matplotlib's error
        points = np.array([bbox.get_points() for bbox in bboxes], dtype=float)
        return Bbox([[points[:, :, 0].min(), points[:, :, 1].min()], [points[:, :, 0].max(), points[:, :, 1].max()]])

    BboxBase.union = staticmethod(union)
    try:
        yield
    finally:
        BboxBase.union = original
