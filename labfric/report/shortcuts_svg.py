"""SVG-writing shortcuts for the report's figures: the same bytes as matplotlib's SVG renderer writes,
at less cost.

matplotlib's SVG renderer (``backend_svg``, matplotlib 3.11) writes a line's markers one
``<use>`` element at a time: for every point it works out the line's style again (colours to hex,
widths to text), builds an attribute dictionary, and passes it through its XML writer, which
escapes every name and value; the points come from a Python generator over the cleaned path.
The shortcuts here write the same characters with the work done once per line instead of once per
point. Each is a context that replaces one matplotlib method while a report figure is drawn and
puts it back after; it is entered only from ``shortcuts.drawing_shortcuts``, which applies the
shortcuts under the matplotlib release they were tested on (``shortcuts.shortcuts_apply``) and
under no other. ``tests/report/test_svg_writing_fast.py`` draws figures with and without each one,
under two styles, and compares the SVG byte for byte.

Beside them, ``renderer_kind``: what measures texts for a renderer. savefig draws through a
``MixedModeRenderer`` that hands every call to an SVG renderer like the one the report's layout
measures with, so memos keyed by the kind (tick label boxes, a legend's best place and its packed
boxes, text layouts, in ``shortcuts``; the packed boxes here) serve the drawing with what the layout
measured instead of measuring it again.

Measured on the demo's first report (72 sections, 98 figures, drawn again in one process by
``python -m labfric.report.drawing_cost``; the code before, d5d9701, and after in turns, best of 3
to 4, load 1.5-2 on 2 cores): 7.08-7.40 -> 6.40-6.80 s CPU, of which ``to_svg`` 5.56-5.80 -> 4.61-4.84 s
(with the collector off, as in the drawing workers: 6.74 -> 6.02 s, ``to_svg`` 5.35 -> 4.62 s),
with ``compact_svg``'s one pass over path data (``figures.py``); every SVG of the page the same
bytes.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from labfric.report.replacing import replaced as _replaced


@contextmanager
def svg_writing_shortcuts():
    """Every shortcut of this module, for one measuring pass or one drawing of a figure (entered by
    ``shortcuts.drawing_shortcuts`` only under the tested matplotlib release)."""
    with _markers_written_at_once(), _packed_boxes_once():
        yield


def renderer_kind(renderer) -> type:
    """The kind of renderer that measures texts for ``renderer``: savefig's ``MixedModeRenderer``
    hands every call to the renderer it wraps (``_renderer``; matplotlib's SVG renderer while
    nothing is rasterized), so it measures as the SVG renderer of the layout's pass does (the same
    text metrics at the SVG's fixed 72 dpi, the same scale of points). Memos keyed by it serve the
    drawing with what the layout's pass measured."""
    return type(getattr(renderer, "_renderer", renderer))


def _marker_points(path, transform, clip):
    """The points at which ``RendererSVG.draw_markers`` puts a marker, as a (n, 2) array, or None
    where the path holds curves. matplotlib walks ``path.iter_segments(transform, clip=clip,
    simplify=False)`` and marks the last vertex of each segment; that generator is the cleaned path
    (``Path.cleaned`` with the same arguments: NaNs removed, clipped, transformed, in C) read up to
    its STOP code one segment at a time. For moves, lines and closes (one vertex per segment) the
    segments' last vertices are the cleaned path's vertices themselves, taken here at once."""
    from matplotlib.path import Path

    cleaned = path.cleaned(transform=transform, remove_nans=True, clip=clip, snap=False, stroke_width=1.0,
                           simplify=False, curves=True, sketch=None)
    codes = cleaned.codes
    stops = np.flatnonzero(codes == Path.STOP)
    end = int(stops[0]) if len(stops) else len(codes)
    codes = codes[:end]
    if not ((codes == Path.MOVETO) | (codes == Path.LINETO) | (codes == Path.CLOSEPOLY)).all():
        return None
    return cleaned.vertices[:end]


@contextmanager
def _markers_written_at_once():
    """A line's markers written as matplotlib writes them, the repeated ``<use>`` elements in one
    string. ``RendererSVG.draw_markers`` (below as it reads in matplotlib 3.11, but for its loop)
    writes one ``<use>`` per point, each with the same reference, the point's x and y
    (``_short_float_fmt``) and the same style: ``_get_style(gc, rgbFace)`` of a graphics context
    the loop never changes, so worked out once here. The first ``<use>`` goes through the XML writer
    as before (it closes the group's start tag); each further one is what the writer writes for it:
    its indentation, the tag, the attributes quoted by the writer's own ``_quote_escape_attrib``, an
    empty style left out, and "/>" with a new line. A line whose path holds curves is marked by the
    original loop; a ``draw_markers`` that is not matplotlib's own is left in place."""
    from matplotlib.backends import backend_svg
    from matplotlib.backends.backend_svg import RendererSVG
    from matplotlib.transforms import Affine2D

    quote, css, number = backend_svg._quote_escape_attrib, backend_svg._generate_css, backend_svg._short_float_fmt
    original = RendererSVG.draw_markers
    if getattr(original, "__module__", None) != backend_svg.__name__:
        # not matplotlib's own (a wrapper that records what the renderer is asked to draw, as the
        # tests of the tick shortcuts use): the shortcut is matplotlib's loop, so it stands aside
        yield
        return

    def draw_markers(self, gc, marker_path, marker_trans, path, trans, rgbFace=None):
        if not len(path.vertices):
            return
        trans_and_flip = self._make_flip_transform(trans)
        points = _marker_points(path, trans_and_flip, (0, 0, self.width * 72, self.height * 72))
        if points is None or not len(points):
            return original(self, gc, marker_path, marker_trans, path, trans, rgbFace)
        writer = self.writer
        path_data = self._convert_path(marker_path, marker_trans + Affine2D().scale(1.0, -1.0), simplify=False)
        style = self._get_style_dict(gc, rgbFace)
        dictkey = (path_data, css(style))
        oid = self._markers.get(dictkey)
        style = css({k: v for k, v in style.items() if k.startswith('stroke')})
        if oid is None:
            oid = self._make_id('m', dictkey)
            writer.start('defs')
            writer.element('path', id=oid, d=path_data, style=style)
            writer.end('defs')
            self._markers[dictkey] = oid
        writer.start('g', **self._get_clip_attrs(gc))
        if gc.get_url() is not None:
            writer.start('a', {'xlink:href': gc.get_url(), 'target': '_blank'})
        use_style = self._get_style(gc, rgbFace)
        xs = [number(x) for x in points[:, 0].tolist()]
        ys = [number(y) for y in points[:, 1].tolist()]
        writer.element('use', attrib={'xlink:href': f'#{oid}', 'x': xs[0], 'y': ys[0], 'style': use_style})
        if len(xs) > 1:
            indent = writer._XMLWriter__indentation[:len(writer._XMLWriter__tags)]
            head = f'{indent}<use xlink:href={quote(f"#{oid}")} x="'
            tail = f'" style={quote(use_style)}/>\n' if use_style else '"/>\n'
            # a number (digits, sign, point) is quoted by the writer in double quotes, nothing escaped
            writer._XMLWriter__write("".join([f'{head}{x}" y="{y}{tail}' for x, y in zip(xs[1:], ys[1:])]))
        if gc.get_url() is not None:
            writer.end('a')
        writer.end('g')

    with _replaced(RendererSVG, draw_markers=draw_markers):
        yield


@contextmanager
def _packed_boxes_once():
    """A packed box's extent and its children's offsets (``VPacker``/``HPacker``
    ``_get_bbox_and_child_offsets``: a legend is a column of rows, each row a handle and a label)
    worked out once per box and kind of renderer (``renderer_kind``) while the context holds (one
    figure's measuring pass and drawing). matplotlib packs the box again at every call: for the
    layout's boxes, the check that nothing is cut, the legend's frame and its drawing, and at the
    drawing once more at each level of the nesting, each time measuring every label. The answer
    depends on the renderer (its scale of points and the texts it measures), the figure's
    resolution, the box's size, padding, spacing, alignment and mode, and which children it shows,
    all in the key, and on what the children hold (label texts and fonts, handle sizes), which
    nothing changes while a figure is measured or drawn. The extent is handed out as a copy
    (callers translate it; none may change the one remembered)."""
    from matplotlib.offsetbox import HPacker, VPacker

    originals = {kind: kind._get_bbox_and_child_offsets for kind in (VPacker, HPacker)}
    memo: dict = {}

    def remembered(original):
        def bbox_and_offsets(box, renderer):
            children = box.get_visible_children()
            figure = box.get_figure(root=True)
            key = (id(box), renderer_kind(renderer), renderer.points_to_pixels(1.0), getattr(figure, "dpi", None),
                   box.width, box.height, box.pad, box.sep, box.align, box.mode, tuple(map(id, children)))
            found = memo.get(key)
            if found is None:
                bbox, offsets = original(box, renderer)
                # the box and its children kept with the answer: their ids stay unique
                found = memo[key] = (bbox.frozen(), list(offsets), box, children)
            return found[0].frozen(), list(found[1])

        return bbox_and_offsets

    with _replaced(VPacker, _get_bbox_and_child_offsets=remembered(originals[VPacker])), \
            _replaced(HPacker, _get_bbox_and_child_offsets=remembered(originals[HPacker])):
        try:
            yield
        finally:
            memo.clear()
