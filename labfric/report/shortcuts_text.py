"""Drawing shortcuts for the text of the report's figures: the same SVG as matplotlib draws, with
the tick labels of an axis placed at once.

A report figure is measured once (``figures._fixed_layout``) and then drawn (``savefig``); at
each, every axis measures its tick labels (``Axis._get_ticklabel_bboxes``: their boxes place the
axis label and the offset text and enter the layout's margins), the demo's report 10,000 label
boxes. The layouts of the labels' texts are shared (``shortcuts._text_layouts_shared``), and the
boxes are remembered per axis state and kind of renderer (``shortcuts._ticks_once_per_pass``, with
``shortcuts_svg.renderer_kind``); what is left of a box is its anchor, the label's position through
its transform, one ``Transform.transform`` call per label (its Python path around two numpy calls
is most of a box's cost). The shortcut here places the anchors of the labels that share a transform
in one call. It is a context that replaces one matplotlib internal (matplotlib 3.11, as those of
``labfric.report.shortcuts``; entered only from ``shortcuts.drawing_shortcuts``, after its
``shortcuts_apply`` check) while a report figure is measured or drawn, and restores it after;
``tests/report/test_shortcuts_text.py`` compares its boxes with matplotlib's to the bit and the
SVG drawn with and without it byte for byte, under two styles.

Measured on the demo's first report (72 sections, 96 figures, drawn again in one process by
``python -m labfric.report.drawing_cost`` with cProfile counting Python calls, which do not vary
with the machine's load as CPU seconds do): 11.50 million calls without this module, 10.90
million with the warm-up's label parsing alone (those calls moved in front of the fork,
``page.warm_matplotlib``), 11.04 million with the anchors placed at once alone, 10.43 million
with both. CPU seconds, without and with it in turns, best of 4 at load 0.9 on 2 cores:
6.94 -> 6.11 s (the warm-up's 0.2 s is not counted by that tool); the page's html phase (the
sections drawn by the 2 drawing workers, the fragment cache off, the warm-up included), best of 4
in turns: 7.00 -> 6.48 s CPU, 3.82 -> 3.65 s wall; every section's SVG the same bytes.

Tried and dropped: the tick label boxes, text layouts and legend packings shared between the
measuring pass's SVG renderer and savefig's ``MixedModeRenderer`` (each measured again by
matplotlib for each renderer): ``shortcuts_svg.renderer_kind`` (report10, merged first) keys the
memos of ``labfric.report.shortcuts`` that way, so this module's own memos only added keys to build
(10.43 -> 10.65 million calls).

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

from labfric.report.replacing import replaced as _replaced


@contextmanager
def text_shortcuts():
    """Every shortcut of this module, for one measuring pass and drawing of a figure (entered from
    ``shortcuts.drawing_shortcuts``: none under a matplotlib release it was not tested on); entered
    first, so that the memos of ``labfric.report.shortcuts`` ask it only what they do not hold."""
    with _tick_label_anchors_at_once():
        yield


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
    number for number. Only for matplotlib's ``Text`` asked with a renderer (a label of another
    class, or no renderer: matplotlib)."""
    from matplotlib.axis import Axis
    from matplotlib.text import Text

    previous = Axis._get_ticklabel_bboxes
    if (previous.__module__, previous.__qualname__) != ("matplotlib.axis", "Axis._get_ticklabel_bboxes"):
        # in place of matplotlib's own computation only: a wrapper of it in place (a memo entered
        # around this figure's drawing, a test's counter) keeps getting every call
        yield
        return

    def label_boxes(axis, ticks, renderer):
        first = [t.label1 for t in ticks if t.label1.get_visible() and t.label1.get_in_layout()]
        second = [t.label2 for t in ticks if t.label2.get_visible() and t.label2.get_in_layout()]
        if renderer is None or any(type(label) is not Text for label in first + second):
            return previous(axis, ticks, renderer)
        return _extents_at_once(first, renderer), _extents_at_once(second, renderer)

    with _replaced(Axis, _get_ticklabel_bboxes=label_boxes):
        yield
