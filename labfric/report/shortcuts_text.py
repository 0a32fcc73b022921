"""Drawing shortcuts for the text of the report's figures: the same SVG as matplotlib draws, with
fewer texts measured and laid out again.

A report figure is measured once (``figures._fixed_layout``: an SVG renderer, ``RendererSVG``) and
then drawn (``savefig``: an SVG renderer wrapped in a ``MixedModeRenderer``, which hands every
question about text to the SVG renderer inside it). matplotlib measures every text again for each
renderer: the tick labels of every axis (their boxes place the axis label and the offset text), the
layout of every text, the boxes of every legend's rows and columns. The answers do not depend on
which of the two renderers asks: both measure text with the same SVG renderer method
(``get_text_width_height_descent``, shared across renderers by ``figures.shared_text_caches``) at
the same resolution (the SVG's 72 dpi, in every key). Each shortcut below is a context that
replaces one matplotlib internal (matplotlib 3.11, as ``labfric.report.shortcuts``; entered only
from ``shortcuts.drawing_shortcuts``, after its ``shortcuts_apply`` check) while a report figure is
measured or drawn, and restores it after. Each remembers an answer under a key holding everything
the answer is computed from, for the SVG renderer and the wrapped one alike; any other renderer
(Agg, a rasterizing pass, TeX) is left to matplotlib. ``tests/report/test_shortcuts_text.py``
draws figures with and without each and compares the SVG byte for byte.

- ``_tick_label_boxes_across_renderers``: the tick labels' boxes of an axis (``Axis.
  _get_ticklabel_bboxes``; 10,000 text extents for the demo's report) measured in the measuring
  pass serve the drawing where the labels and the axes' geometry are the same (the drawing is
  done where the measuring pass left the axes).
- ``_text_layouts_across_renderers``: a text's layout (``Text._get_layout``) made for the SVG
  renderer serves the wrapped one (``shortcuts._text_layouts_shared`` keys its layouts by the
  renderer's class, so each text was laid out twice).
- ``_legend_boxes_across_renderers``: the boxes and offsets of a legend's rows and columns
  (``VPacker``/``HPacker._get_bbox_and_child_offsets``) computed once per content and resolution:
  matplotlib packs each legend again from its texts for every question (its size, its offset, its
  drawing, each row's drawing: 800 packings for the demo's 89 legends).

Measured on the demo's first report (72 sections, 98 figures, ``python -m labfric.report.drawing_cost``
on a finished run, this module's shortcuts and the warm-up's label parsing off and on in turns, 8
times each, load 1.6-2.4 on 2 cores): 7.09 -> 6.49 s CPU at best, 7.9 -> 6.9 s at the median; in
``to_svg`` 5.54 -> 4.95 s at best (0.2 s of it the label parsing moved to ``page.warm_matplotlib``,
which that tool does not count); tick label extents measured 10,192 -> 1,900 times one by one, the
SVG of every section the same byte for byte.

Not here, measured: mathtext parsing (81 parses of 40 strings for the demo's report, 5-7 ms each,
0.6-0.9 s of CPU in one process). Each distinct label is parsed twice per process, once at 100 pt
for its extent (``TextToPath`` measures at that size and scales) and once at its own size to draw
its glyphs; ``figures.shared_text_caches`` keeps both for the process, and no byte-identical way
to share one parse between the two sizes exists (the glyph metrics are rounded at each size). What
the two drawing workers of the demo parsed twice, each for itself (the decade labels from 1e-16 to
1e8: 35 of their 111 parses), ``page.warm_matplotlib`` now parses once before they fork (0.2 s).
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np


@contextmanager
def text_shortcuts():
    """Every shortcut of this module, for one measuring pass and drawing of a figure (entered from
    ``shortcuts.drawing_shortcuts``: none under a matplotlib release it was not tested on). Each
    wraps what is in place when it is entered and keys its answers by renderer kind, not renderer,
    so it holds inside or outside the shortcuts of ``labfric.report.shortcuts``."""
    # the anchors entered before the boxes: the boxes' memo asks them on a miss
    with _text_layouts_across_renderers(), _tick_label_anchors_at_once(), _tick_label_boxes_across_renderers(), \
            _legend_boxes_across_renderers():
        yield


@contextmanager
def _replaced(owner, **attributes):
    """``owner``'s attributes replaced for the context, the originals put back after it (also when
    a drawing fails); as ``shortcuts._replaced``, which this module does not import (``shortcuts``
    imports this one)."""
    originals = {name: getattr(owner, name) for name in attributes}
    for name, value in attributes.items():
        setattr(owner, name, value)
    try:
        yield
    finally:
        for name, value in originals.items():
            setattr(owner, name, value)


def _svg_kind(renderer) -> str | None:
    """"svg" for the SVG renderer and for a ``MixedModeRenderer`` drawing vectors with one (every
    text question it is asked goes to that SVG renderer); None for any other renderer, and for a
    mixed one while it rasterizes."""
    from matplotlib.backends.backend_mixed import MixedModeRenderer
    from matplotlib.backends.backend_svg import RendererSVG

    kind = type(renderer)
    if kind is RendererSVG or (kind is MixedModeRenderer and type(renderer._renderer) is RendererSVG):
        return "svg"
    return None


def _font_key(prop) -> tuple:
    """What a ``FontProperties`` is compared by (matplotlib 3.11's ``__hash__`` hashes its attribute
    values, ``__eq__`` compares the hashes): the values themselves, a tuple that a later change of
    the object cannot change."""
    return tuple(prop.__dict__.values())


def _layout_key(text) -> tuple | None:
    """Everything a text's layout (``Text._get_layout``) is computed from but the renderer and the
    resolution: its string (and whether its dollars mean mathtext), font, rotation, alignments and
    line spacing; None for what this module leaves to matplotlib (a text that wraps, whose width
    depends on where it stands; TeX; a rotation that follows the text's transform; a class of text
    other than matplotlib's own). The font is its properties, as in matplotlib's own text caches
    and ``figures.shared_text_caches``: the font file a family name finds is taken to stay the same
    for the process (rcParams' family lists are not changed between figures)."""
    if type(text).__name__ not in ("Text", "Annotation") or text.get_wrap() or text.get_usetex() \
            or getattr(text, "_transform_rotates_text", False):
        return None
    return (text.get_text(), text.get_parse_math(), _font_key(text._fontproperties), text.get_rotation(),
            text.get_rotation_mode(), text._horizontalalignment, text._verticalalignment, text._get_multialignment(),
            text._linespacing)


#: text layouts by (layout key, resolution, renderer kind), kept for the process as
#: ``shortcuts._TEXT_LAYOUTS`` is (forked drawing workers inherit them)
_LAYOUTS: dict = {}


@contextmanager
def _text_layouts_across_renderers():
    """A text laid out once for the SVG renderer and the wrapped one. ``Text._get_layout`` asks the
    renderer for the extents of its lines and of "lp" (``_get_text_metrics_with_cache``) and whether
    it has font height metrics of its own; a ``MixedModeRenderer`` answers each by its SVG
    renderer's method, so the layout is the same number for number. Keyed by the text's layout key
    and the figure's resolution (the layout scales the font's line metrics by it)."""
    from matplotlib.text import Text

    previous = Text._get_layout

    def layout(text, renderer):
        kind = _svg_kind(renderer)
        key = None if kind is None else _layout_key(text)
        if key is None:
            return previous(text, renderer)
        key = (key, text.get_figure(root=True).dpi, kind)
        found = _LAYOUTS.get(key)
        if found is None:
            found = _LAYOUTS[key] = previous(text, renderer)
        return found

    with _replaced(Text, _get_layout=layout):
        yield


def _label_state(label) -> tuple:
    """What a tick label's box is computed from besides its axes' geometry: whether it is measured
    at all (visible, in the layout), its layout key, its position and its transform (the object: the
    tick makes a new one when its padding changes; what it computes follows the axes' geometry)."""
    if not label.get_visible():
        return (id(label), False)
    return (id(label), True, label.get_in_layout(), _layout_key(label), label._x, label._y, id(label._transform))


@contextmanager
def _tick_label_boxes_across_renderers():
    """An axis' tick label boxes (``Axis._get_ticklabel_bboxes``) measured once for the measuring
    pass and the drawing. A box is the label's layout (``_text_layouts_across_renderers``: the same
    for both renderers) moved to where the label's transform puts its anchor; that transform is
    made of the axes' transforms (its box on the canvas, its view limits, the scales of its two
    axes) and the tick's padding (in points, through the figure's resolution), all in the key with
    every label's own state. Only on matplotlib's plain ``Axes`` (colour bars, twins and insets are
    ones); an axes of another class may place its labels by other means."""
    from matplotlib.axes import Axes
    from matplotlib.axis import Axis

    previous = Axis._get_ticklabel_bboxes
    memo: dict = {}

    def label_boxes(axis, ticks, renderer):
        kind = _svg_kind(renderer)
        axes = axis.axes
        if kind is None or type(axes) is not Axes:
            return previous(axis, ticks, renderer)
        labels = [_label_state(t.label1) + _label_state(t.label2) for t in ticks]
        if any(len(state) > 2 and state[3] is None for state in labels):
            return previous(axis, ticks, renderer)  # a label matplotlib lays out alone
        now = (axis.get_figure(root=True).dpi, tuple(axes.bbox.bounds), tuple(axes.viewLim.bounds),
               id(axes.xaxis._scale), id(axes.yaxis._scale), kind, tuple(labels))
        key = id(axis)
        found = memo.get(key)
        if found is None or found[0] != now:
            # the ticks, their labels and the scales are kept with the answer: their ids stay unique
            found = memo[key] = (now, previous(axis, ticks, renderer), list(ticks), axes.xaxis._scale,
                                 axes.yaxis._scale, axis)
        return list(found[1][0]), list(found[1][1])

    with _replaced(Axis, _get_ticklabel_bboxes=label_boxes):
        try:
            yield
        finally:
            memo.clear()


def _pointwise_exact(transform) -> bool:
    """Whether ``transform`` maps an array of points to the very numbers it gives each point alone:
    made of affine parts (matplotlib's ``affine_transform``, row by row) and base-10 or base-2 log
    scales (numpy's ``log10``/``log2``, whose loop takes the same path for one element as for many),
    joined by composition, blending or a wrapper. Not the natural logarithm (symlog, a base-e log
    scale): numpy may take a SIMD path for some arrays and the C library's for others, which can
    differ in the last bit; nor any other scale or transform."""
    from matplotlib.scale import LogTransform
    from matplotlib.transforms import BlendedGenericTransform, CompositeGenericTransform, TransformWrapper

    if transform.is_affine:
        return True
    kind = type(transform)
    if kind is LogTransform:
        return transform.base in (10, 2)
    if kind is CompositeGenericTransform:
        return _pointwise_exact(transform._a) and _pointwise_exact(transform._b)
    if kind is BlendedGenericTransform:
        return _pointwise_exact(transform._x) and _pointwise_exact(transform._y)
    if kind is TransformWrapper:
        return _pointwise_exact(transform._child)
    return False


def _extents_at_once(labels: list, renderer) -> list:
    """What ``label.get_window_extent(renderer)`` gives for each label (visible texts of matplotlib's
    own class), with the anchors of the labels that share a transform transformed in one call."""
    from matplotlib.transforms import Bbox

    boxes: list = [None] * len(labels)
    by_transform: dict = {}
    for i, label in enumerate(labels):
        by_transform.setdefault(id(label.get_transform()), []).append(i)
    for places in by_transform.values():
        transform = labels[places[0]].get_transform()
        if len(places) == 1 or not _pointwise_exact(transform):
            for i in places:
                boxes[i] = labels[i].get_window_extent(renderer)
            continue
        anchors = transform.transform(np.array([labels[i].get_unitless_position() for i in places], dtype=float))
        for i, (x, y) in zip(places, anchors):
            label = labels[i]
            if label.get_text() == "":
                boxes[i] = Bbox.from_bounds(x, y, 0, 0)  # an empty label: a point where its anchor is
            else:
                label._renderer = renderer  # as get_window_extent leaves it
                boxes[i] = label._get_layout(renderer)[0].translated(x, y)
    return boxes


@contextmanager
def _tick_label_anchors_at_once():
    """An axis' tick label boxes (``Axis._get_ticklabel_bboxes``) with the labels' anchors placed by
    one call of their transform instead of one call per label. ``Text.get_window_extent`` puts a
    label's layout box at its anchor, the label's position through its transform (for an empty
    label, most minor tick labels of a log axis, a box of no size at the anchor); a tick's labels of
    one side share their transform, and a transform maps each point of an array on its own, by the
    same operations as a single point where it is made of affine parts and base-10 or base-2 log
    scales (``_pointwise_exact``; any other transform: each label alone), so each box is the same
    number for number. Only for
    matplotlib's ``Text`` asked with a renderer (an axis of another kind, or no renderer: matplotlib)."""
    from matplotlib.axis import Axis
    from matplotlib.text import Text

    previous = Axis._get_ticklabel_bboxes

    def label_boxes(axis, ticks, renderer):
        first = [t.label1 for t in ticks if t.label1.get_visible() and t.label1.get_in_layout()]
        second = [t.label2 for t in ticks if t.label2.get_visible() and t.label2.get_in_layout()]
        if renderer is None or any(type(label) is not Text for label in first + second):
            return previous(axis, ticks, renderer)
        return _extents_at_once(first, renderer), _extents_at_once(second, renderer)

    with _replaced(Axis, _get_ticklabel_bboxes=label_boxes):
        yield


def _box_key(box) -> tuple | None:
    """Everything a legend box's size and its children's offsets are computed from: for a packer its
    padding, separation, fixed width and height, alignment and mode and the keys of its visible
    children; for a text area its layout key and baseline rule; for a drawing area (a legend's
    handle) its size and descents. None where anything else is inside (a box whose size follows a
    transform, a text matplotlib lays out alone)."""
    from matplotlib.offsetbox import DrawingArea, HPacker, TextArea, VPacker

    kind = type(box)
    if kind is HPacker or kind is VPacker:
        children = []
        for child in box.get_visible_children():
            child_key = _box_key(child)
            if child_key is None:
                return None
            children.append(child_key)
        return (kind, id(box), box.pad, box.sep, box.width, box.height, box.align, box.mode, tuple(children))
    if kind is TextArea:
        layout = _layout_key(box._text)
        return None if layout is None else (kind, id(box), box._multilinebaseline, layout)
    if kind is DrawingArea:
        return (kind, id(box), box.width, box.height, box.xdescent, box.ydescent)
    return None


@contextmanager
def _legend_boxes_across_renderers():
    """A legend's rows and columns packed once per content and resolution. matplotlib packs a
    legend (a ``VPacker`` of ``HPacker`` columns of handles and texts) from its children's boxes
    each time anyone asks: the legend's size for the layout, its place (``loc="best"`` asks for its
    size), its frame, its drawing, and then again for each row as it is drawn. The answer depends on
    what ``_box_key`` holds, on the figure's resolution (a text's layout) and on the renderer's
    points-to-pixels factor (padding, separation, handle sizes), all in the key, and on the
    renderer kind (the same texts measured alike). What a packing does besides (it sets the width
    of children in "expand" mode, a text area's baseline shift) it did when first asked, from the
    same key."""
    from matplotlib.offsetbox import HPacker, VPacker

    memo: dict = {}

    def once(previous):
        def bbox_and_offsets(box, renderer):
            kind = _svg_kind(renderer)
            key = None if kind is None else _box_key(box)
            if key is None:
                return previous(box, renderer)
            key = (key, box.get_figure(root=True).dpi, renderer.points_to_pixels(1.0), kind)
            found = memo.get(key)
            if found is None:
                found = memo[key] = (previous(box, renderer), box)  # the box kept: the ids in the key stay unique
            bbox, offsets = found[0]
            return bbox, list(offsets)

        return bbox_and_offsets

    with _replaced(VPacker, _get_bbox_and_child_offsets=once(VPacker._get_bbox_and_child_offsets)), \
            _replaced(HPacker, _get_bbox_and_child_offsets=once(HPacker._get_bbox_and_child_offsets)):
        try:
            yield
        finally:
            memo.clear()
