"""Figures for the report: the default view of each input file, and Figure -> SVG/PNG.

matplotlib is imported here, never at ``import labfric``. Figures are built as
``matplotlib.figure.Figure`` objects (no pyplot state, no display needed).
"""

from __future__ import annotations

import io
import re
from contextlib import contextmanager
from functools import lru_cache
from typing import Any

import numpy as np

from labfric.analysis import ReportSection


def new_figure(width: float = 6.4, height: float = 4.0, ncols: int = 1, nrows: int = 1):
    """A Figure and its axes, without pyplot (safe on a machine without a display)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes.ravel() if nrows * ncols > 1 else axes[0, 0]


def _texts(fig):
    """The figure's texts a plugin writes (titles, axis labels, legends, annotations, colourbar
    labels), without walking every tick (``findobj`` over a figure builds all its ticks: it was a
    fifth of a report's drawing time)."""
    yield from fig.texts
    for legend in fig.legends:
        yield from legend.get_texts()
    for ax in fig.axes:
        yield from (ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label)
        yield from ax.texts
        legend = ax.get_legend()
        if legend is not None:
            yield from legend.get_texts()
            if legend.get_title().get_text():
                yield legend.get_title()


def _prepare(fig) -> dict:
    """Axis labels never clipped, one spelling per unit, text readable: the savefig options for ``fig``."""
    from labfric.report.headline import one_unit_spelling

    for text in _texts(fig):
        label = text.get_text()
        if label and ("um" in label or "μm" in label):
            fixed = one_unit_spelling(label)
            if fixed != label:
                text.set_text(fixed)
    _readable_text(fig)
    engine = fig.get_layout_engine()
    if engine is None or isinstance(engine, ConstrainedLayoutEngine()):
        return _fixed_layout(fig)
    # a figure with another layout engine fits its labels; any other is cropped to what it
    # draws, so no label is cut off
    return {} if fig.get_layout_engine() is not None else {"bbox_inches": "tight", "pad_inches": 0.05}


#: no text in a report figure smaller than this (points): 7.5 pt is 10 px at the page's scale of 1
MIN_FONT_PT = 7.5
#: the width (pt) a figure is shown at on the page at most: the section's column at a 1280 px window
#: (941 px, measured by the browser test) at 96 px per 72 pt. A wider figure is scaled down to it
#: (``.svgwrap svg{max-width:100%}``), its text with it
PAGE_FIGURE_WIDTH_PT = 941 * 72 / 96


def min_font_pt(fig) -> float:
    """The smallest text size (pt) that ``fig`` shows at 10 px or more on the page: MIN_FONT_PT, raised
    by the factor the page scales a figure wider than its column down (a 10 in figure: 7.65 pt).
    Its canvas width bounds what is saved (the tight box is no wider unless a legend sticks out)."""
    width_pt = fig.get_size_inches()[0] * 72.0
    return MIN_FONT_PT * max(1.0, width_pt / PAGE_FIGURE_WIDTH_PT)


def _readable_text(fig) -> None:
    """Tick labels, legends and annotations at least ``min_font_pt`` (plugins ask for 6 or 7 pt
    legends)."""
    smallest = min_font_pt(fig)
    for text in _texts(fig):
        if text.get_text() and text.get_fontsize() < smallest:
            text.set_fontsize(smallest)
    from matplotlib.font_manager import FontProperties

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for kw, which in ((axis._major_tick_kw, "major"), (axis._minor_tick_kw, "minor")):
                size = kw.get("labelsize")
                if size is not None and FontProperties(size=size).get_size_in_points() < smallest:
                    axis.set_tick_params(which=which, labelsize=smallest)


def ConstrainedLayoutEngine():  # noqa: N802 (the class, imported late: matplotlib is not imported at labfric import)
    from matplotlib.layout_engine import ConstrainedLayoutEngine as engine

    return engine


def _fixed_layout(fig) -> dict:
    """Margins measured once, then fixed: the layout of ``tight_layout`` with the SVG renderer's own
    text extents, instead of the constrained layout engine. Constrained layout is the better layout
    but costs an extra draw pass and two measuring passes per savefig (43 % of a first report);
    this is one measuring pass, whose text extents the shared caches make cheap. What still does not
    fit the canvas (a legend or colourbar outside the axes) is saved with the canvas grown to it
    (``bbox_inches="tight"``), so no label is ever clipped."""
    from matplotlib._tight_layout import get_subplotspec_list, get_tight_layout_figure
    from matplotlib.backends.backend_svg import RendererSVG

    dpi = fig.dpi
    fig.set_layout_engine(None)  # not "none": its placeholder engine refuses subplots_adjust
    fig.set_dpi(72)  # the SVG's own resolution, so text and axes are measured at the scale drawn
    try:
        width, height = fig.get_size_inches() * 72
        renderer = RendererSVG(width, height, io.StringIO())
        axes = [ax for ax in fig.axes if ax.get_subplotspec() is not None]
        adjust = {}
        with shared_text_caches():
            if axes:
                import warnings

                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    adjust = get_tight_layout_figure(fig, axes, get_subplotspec_list(axes), renderer, pad=1.08)
                if adjust:
                    fig.subplots_adjust(**adjust)
            # tight_layout makes room for what its axes hold (tick labels, labels, legends, titles)
            # unless a label is longer than the figure itself: those are measured (cheap, their
            # extents are cached); a figure with texts, legends or axes outside the grid is measured whole
            if adjust and not (fig.texts or fig.legends or len(axes) < len(fig.axes)):
                if all(_inside(artist.get_window_extent(renderer), width, height) for ax in axes
                       for artist in (ax.xaxis.label, ax.yaxis.label, ax.title, ax.get_legend())
                       if artist is not None and artist.get_visible() and
                       (not hasattr(artist, "get_text") or artist.get_text())):
                    return {}
            box = fig.get_tightbbox(renderer)
        slack = 0.03  # inches: a descender's width over the edge is not a clipped label
        fits = box is not None and box.x0 >= -slack and box.y0 >= -slack and \
            box.x1 <= width / 72 + slack and box.y1 <= height / 72 + slack
    finally:
        fig.set_dpi(dpi)
    return {} if fits else {"bbox_inches": "tight", "pad_inches": 0.05}


def _inside(box, width: float, height: float, slack: float = 2.0) -> bool:
    """Whether a box in points (the SVG's 72 dpi) lies on the canvas, within ``slack`` points."""
    return box.x0 >= -slack and box.y0 >= -slack and box.x1 <= width + slack and box.y1 <= height + slack


#: text extents and mathtext layouts, shared by every SVG renderer of this process. matplotlib keeps
#: them per renderer and every savefig makes a new renderer, so a report of 80 figures parsed the
#: same 40 log tick labels ("$10^{-2}$") 1,094 times (25 % of its drawing time). The SVG is the same
#: byte for byte: the extents depend only on the string, the font properties and the SVG's fixed
#: 72 dpi, all in the key.
_TEXT_EXTENTS: dict = {}
_SHARED_TEXT_TO_PATH: list = []
_CACHES_ACTIVE: list = []  # True while shared_text_caches is entered


class _CachedMathText:
    """A mathtext parser whose cache is shared and not limited to matplotlib's 50 entries."""

    def __init__(self, parser):
        self._parser = parser
        self._cache: dict = {}

    def parse(self, s, dpi=72, prop=None, *, antialiased=None):
        key = (s, dpi, None if prop is None else prop.copy(), antialiased)
        found = self._cache.get(key)
        if found is None:
            found = self._cache[key] = self._parser.parse(s, dpi, prop, antialiased=antialiased)
        return found

    def __getattr__(self, name):
        return getattr(self._parser, name)


@contextmanager
def shared_text_caches():
    """While drawing SVGs: one TextToPath (with a shared mathtext cache) for every new renderer, and
    text extents remembered across renderers."""
    import matplotlib.text as mtext
    from matplotlib.backends.backend_svg import RendererSVG

    if _CACHES_ACTIVE:  # inside another: that one's caches and shortcuts hold (one memo per figure)
        yield
        return
    if not _SHARED_TEXT_TO_PATH:
        shared = mtext.TextToPath()
        shared.mathtext_parser = _CachedMathText(shared.mathtext_parser)
        _SHARED_TEXT_TO_PATH.append(shared)
    shared = _SHARED_TEXT_TO_PATH[0]
    original_class = mtext.TextToPath
    original_extent = RendererSVG.get_text_width_height_descent

    def extent(self, s, prop, ismath):
        if ismath == "TeX":
            return original_extent(self, s, prop, ismath)
        key = (s, prop.copy(), ismath)
        found = _TEXT_EXTENTS.get(key)
        if found is None:
            found = _TEXT_EXTENTS[key] = original_extent(self, s, prop, ismath)
        return found

    mtext.TextToPath = lambda: shared  # what RendererBase.__init__ calls
    RendererSVG.get_text_width_height_descent = extent
    _CACHES_ACTIVE.append(True)
    try:
        from labfric.report.shortcuts import drawing_shortcuts

        with drawing_shortcuts():
            yield
    finally:
        _CACHES_ACTIVE.pop()
        mtext.TextToPath = original_class
        RendererSVG.get_text_width_height_descent = original_extent


def to_svg(fig) -> str:
    import matplotlib

    # one context over the measuring pass and the drawing: the ticks located and formatted for the
    # layout serve the drawing where the layout left the tick space as it was
    with shared_text_caches():
        options = _prepare(fig)
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "labfric"}):
            buf = io.StringIO()
            fig.savefig(buf, format="svg", metadata={"Date": None}, **options)
    return compact_svg(buf.getvalue())


_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.S)


def _without_metadata(svg: str) -> str:
    """What ``_METADATA.sub("", svg)`` gives (each ``<metadata>`` element with the whitespace before
    it removed), found by ``str.find``: the pattern, which opens with any whitespace, was tried at every
    position of the SVG (a tenth of ``compact_svg``)."""
    parts, at = [], 0
    while True:
        start = svg.find("<metadata>", at)
        end = svg.find("</metadata>", start) if start >= 0 else -1
        if end < 0:
            parts.append(svg[at:])
            return "".join(parts)
        parts.append(svg[at:start].rstrip())
        at = end + len("</metadata>")


_GEOMETRY = re.compile(r'(\s(?:d|x|y|x1|x2|y1|y2|width|height|cx|cy|r|points|viewBox)=")([^"]*)"')
_DECIMALS = re.compile(r"(-?\d+\.\d{2,})")
_BETWEEN_TAGS = re.compile(r">\s+<")
_ID = re.compile(r'\sid="([^"]+)"')
_USE_RUN = re.compile(r'(<use xlink:href="(#[^"]+)" x="[^"]+" y="[^"]+" style="([^"]+)"/>)'
                      r'(?:<use xlink:href="\2" x="[^"]+" y="[^"]+" style="\3"/>)+')
_USE_STYLE = re.compile(r' style="[^"]+"/>')
#: what refers to an id in matplotlib's SVG: url(#id) in clip-path, href="#id" in <use>
_REFERENCE = re.compile(r'(?:url\(|href=")#([^)"]+)')
_REFERENCE_PLACE = re.compile(r'(url\(|href=")#([^)"]+)')


def _round(match: re.Match) -> str:
    text = f"{float(match.group(1)):.1f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _numbers_rounded(value: str) -> str:
    """An attribute's numbers to 0.1 pt, its whitespace single spaces."""
    return " ".join(_DECIMALS.sub(_round, value).split())


#: ``_numbers_rounded`` remembered for the short attributes, which repeat across a figure (a tick's or
#: a label's x and y)
_short_numbers_rounded = lru_cache(maxsize=65536)(_numbers_rounded)


def _geometry(match: re.Match) -> str:
    """One geometry attribute compacted: numbers to 0.1 pt, and path data (``d``) as relative moves.
    A path of moves and lines as matplotlib writes it goes straight from its numbers to the relative
    moves (``_plain_lines_relative``, the same text); any other is rounded, then made relative."""
    lead, value = match.group(1), match.group(2)
    if lead != ' d="':  # the relative moves are for path data after a space, as matplotlib writes it
        return f'{lead}{_short_numbers_rounded(value) if len(value) < 64 else _numbers_rounded(value)}"'
    fast = _plain_lines_relative(value)
    if fast is None:
        fast = relative_path_data(_numbers_rounded(value))
    return f' d="{fast}"'


def compact_svg(svg: str) -> str:
    """The SVG matplotlib writes, a third of the size and the same picture: from ``<svg`` on, no
    metadata, coordinates to 0.1 pt (0.13 px on a 1280 px page), no indentation, and no
    ids that nothing refers to (matplotlib names every group; the page keeps only the clip paths,
    glyphs and markers that ``#id`` points to), path data as relative moves, short ids, paths clipped
    alike grouped under one clip; in Chromium the demo's 104 figures differ in 16 pixels of 900,000 drawn.
    Path data goes from matplotlib's numbers to relative moves in one pass (``_geometry``): the demo's
    99 figures compacted in 1.09 s of CPU before, 0.44 s after, the same bytes."""
    svg = _without_metadata(svg[svg.find("<svg"):])
    svg = _GEOMETRY.sub(_geometry, svg)  # coordinates to 0.1 pt, path data as relative moves
    svg = _BETWEEN_TAGS.sub("><", svg)
    # a line's markers: one <use> per point, each with the line's style; the style once, on a group
    svg = _USE_RUN.sub(lambda m: f'<g style="{m.group(3)}">'
                       + _USE_STYLE.sub("/>", m.group(0)) + "</g>", svg)
    referenced = set(_REFERENCE.findall(svg))
    svg = _ID.sub(lambda m: m.group(0) if m.group(1) in referenced else "", svg)
    svg = re.sub(r"<!--.*?-->", "", svg, flags=re.S)
    svg = _short_ids(svg)
    svg = _NO_ROTATION.sub("", svg)  # a label's rotation by 0 degrees (most of the transforms)
    return _styles_as_classes(_clip_runs_grouped(_bare_groups_dropped(svg)))


#: matplotlib writes 'rotate(-0 x y)' on every text label: no rotation at all
_NO_ROTATION = re.compile(r' transform="rotate\(-?0 -?[\d.]+(?:e-?\d+)? -?[\d.]+(?:e-?\d+)?\)"')
_CLIP_RUN = re.compile(r'(<path clip-path="(url\(#[^)]+\))"[^>]*/>)(?:<path clip-path="\2"[^>]*/>)+')


def _clip_runs_grouped(svg: str) -> str:
    """Paths one after the other clipped alike (every grid line, every curve of an axes): the clip
    once, on a group around them (a clip is a mask: clipping each or the group draws the same)."""
    return _CLIP_RUN.sub(lambda m: f'<g clip-path="{m.group(2)}">'
                         + m.group(0).replace(f' clip-path="{m.group(2)}"', "") + "</g>", svg)


_PATH_TOKEN = re.compile(r"[MLQCZmlqcz]|-?\d*\.?\d+")
#: coordinate pairs per segment of each command matplotlib writes
_PAIRS = {"M": 1, "L": 1, "Q": 2, "C": 3}


@lru_cache(maxsize=65536)
def _tenths(n: int) -> str:
    """A length in tenths of a point, as short as SVG reads it: 12 -> '1.2', 5 -> '.5', -5 -> '-.5'."""
    sign, n = ("-", -n) if n < 0 else ("", n)
    whole, tenth = divmod(n, 10)
    return sign + (str(whole) if whole else "") + (f".{tenth}" if tenth else "" if whole else "0")


def relative_path_data(d: str) -> str:
    """matplotlib's absolute path data ('M 69 234.1 L 69.1 234 L ...', coordinates already to 0.1 pt)
    as relative moves from point to point ('m69 234.1.1-.1...'): the same points to the tenth (the
    steps are exact differences of the rounded coordinates, no error adds up), about half the
    characters. A line of thousands of points is most of a report's bytes. Path data with a command
    matplotlib does not write, or with coordinates finer than 0.1 pt, is kept as it is."""
    tokens = _PATH_TOKEN.findall(d)
    if "".join(tokens) != "".join(d.split()):
        return d
    fast = _lines_relative(tokens)
    if fast is not None:
        return fast
    out: list[str] = []
    x = y = x0 = y0 = 0  # the current point and the subpath's start, in tenths
    i, last = 0, ""
    while i < len(tokens):
        cmd = tokens[i]
        i += 1
        if cmd in "Zz":
            out.append("z")
            x, y, last = x0, y0, "z"
            continue
        pairs = _PAIRS.get(cmd)
        if pairs is None:
            return d
        numbers = []
        while i < len(tokens) and tokens[i] not in "MLQCZmlqcz":
            value = round(float(tokens[i]) * 10)
            if abs(value - float(tokens[i]) * 10) > 1e-6:
                return d  # finer than a tenth: not ours to round
            numbers.append(value)
            i += 1
        if not numbers or len(numbers) % (2 * pairs):
            return d
        for k in range(0, len(numbers), 2 * pairs):
            seg = numbers[k:k + 2 * pairs]
            letter = cmd.lower()
            # after 'm' and 'l' a bare pair is another 'l'; after 'c' or 'q' another of the same
            implicit = letter == "l" and last in ("m", "l") or letter == last and letter in "cq"
            text = ""
            for j in range(0, len(seg), 2):
                for value in (seg[j] - x, seg[j + 1] - y):
                    num = _tenths(value)
                    text += num if (not text and implicit is False) or num.startswith("-") else " " + num
            out.append(text if implicit else letter + text.lstrip())
            x, y = seg[-2], seg[-1]
            if letter == "m":
                x0, y0 = x, y
            last = letter
    return "".join(out)


def _lines_relative(tokens: list[str]) -> str | None:
    """``relative_path_data`` of path data made only of moves and lines, each with one point ('M x y
    L x y L x y ...': a curve, a grid line, most of a report's bytes), the numbers converted at once
    with numpy; None for any other path (the general loop takes it). The same text: numpy's ``rint``
    rounds halves to even as Python's ``round`` does, and the steps are the same exact differences."""
    if len(tokens) % 3 or len(tokens) < 3:
        return None
    letters = tokens[0::3]
    if any(letter not in ("M", "L") for letter in letters):
        return None
    try:
        values = np.array(tokens[1::3] + tokens[2::3], dtype=float) * 10
    except ValueError:  # a command where a number should be
        return None
    tenths = np.rint(values)
    if not np.all(np.abs(tenths - values) <= 1e-6):
        return None  # finer than a tenth: not ours to round
    return _relative_moves(letters, tenths.astype(np.int64))


#: path data of moves and lines as matplotlib writes it ('M 69.045384 74.889859 \nL 69.133983 ...')
_PLAIN_LINES = re.compile(r"(?:[ML] -?\d+(?:\.\d+)? -?\d+(?:\.\d+)?\s+)+")


def _plain_lines_relative(d: str) -> str | None:
    """``relative_path_data`` of matplotlib's path data of moves and lines after ``compact_svg``'s
    rounding of each number to 0.1 pt, taken from the numbers as written in one step (rounding,
    then converting, was two passes over every coordinate of a report: half of ``compact_svg``);
    None for any other path data. The same tenths: ``rint(10 v)`` is the decimal rounding of ``v``
    to one place (``f"{v:.1f}"``, correctly rounded) wherever ``10 v`` lies farther than 1e-6 from
    a half, the error of the product being 1e-13 at most for coordinates below 1e9; the numbers
    nearer a half are rounded as text, as the rounding pass rounds them."""
    if not _PLAIN_LINES.fullmatch(d):
        return None
    tokens = d.split()
    numbers = tokens[1::3] + tokens[2::3]
    values = np.array(numbers, dtype=float)
    if np.abs(values).max() >= 1e9:
        return None
    scaled = values * 10
    tenths = np.rint(scaled)
    for i in np.flatnonzero(np.abs(scaled - tenths) > 0.5 - 1e-6).tolist():
        tenths[i] = round(float(_DECIMALS.sub(_round, numbers[i])) * 10)
    return _relative_moves(tokens[0::3], tenths.astype(np.int64))


@lru_cache(maxsize=65536)
def _spaced(n: int) -> str:
    """``_tenths(n)`` as the second number of a pair or a bare pair's first: after a space, unless
    its minus sign parts it from the number before."""
    text = _tenths(n)
    return text if text.startswith("-") else " " + text


def _relative_moves(letters: list[str], points) -> str:
    """Moves ('M') and lines ('L') to the points (tenths of a point: all x, then all y) as relative
    path data, a bare pair after 'm' or 'l' being another 'l' (so every line but a first one)."""
    n = len(letters)
    dx = np.diff(points[:n], prepend=0).tolist()
    dy = np.diff(points[n:], prepend=0).tolist()
    parts = list(map(str.__add__, map(_spaced, dx), map(_spaced, dy)))
    for i in [i for i, letter in enumerate(letters) if letter == "M"] + ([0] if letters[0] == "L" else []):
        parts[i] = letters[i].lower() + _tenths(dx[i]) + _spaced(dy[i])
    return "".join(parts)


def _short_ids(svg: str) -> str:
    """matplotlib's ids (clip paths, glyphs, markers: ten hex digits of a hash) renamed 'a', 'b',
    ... in the order they appear: a line's every marker refers to its id, so its length counts
    thousands of times. ``unique_svg_ids`` makes them unique in the page."""
    names: dict[str, str] = {}

    def name(old: str) -> str:
        if old not in names:
            n, text = len(names), ""
            while True:
                n, r = divmod(n, 26)
                text = chr(97 + r) + text
                if not n:
                    break
                n -= 1
            names[old] = text
        return names[old]

    for old in _ID.findall(svg):
        name(old)
    svg = _ID.sub(lambda m: f' id="{names[m.group(1)]}"', svg)
    svg = _REFERENCE_PLACE.sub(lambda m: f"{m.group(1)}#{names.get(m.group(2), m.group(2))}", svg)
    return svg.replace(' xlink:href="#', ' href="#')


def _bare_groups_dropped(svg: str) -> str:
    """``<g>`` without attributes (the groups whose ids were dropped) change nothing: unwrapped."""
    out, stack, last = [], [], 0
    for m in re.finditer(r"<g>|<g\s[^>]*>|</g>", svg):
        tag = m.group(0)
        if tag == "</g>":
            bare = stack.pop() if stack else False
        else:
            bare = tag == "<g>"
            stack.append(bare)
        out.append(svg[last:m.start()])
        if not bare:
            out.append(tag)
        last = m.end()
    out.append(svg[last:])
    return "".join(out)


_STYLE = re.compile(r' style="([^"]{16,})"')


def _styles_as_classes(svg: str) -> str:
    """A style written more than once (every tick, every grid line) becomes a class named by its
    hash, defined in the SVG's own <style>: the same style always gets the same name, so the
    classes of two figures of one page never disagree."""
    import hashlib
    from collections import Counter

    counts = Counter(_STYLE.findall(svg))
    names = {style: "s" + hashlib.sha1(style.encode()).hexdigest()[:7] for style, n in counts.items() if n > 1}
    if not names:
        return svg
    svg = _STYLE.sub(lambda m: f' class="{names[m.group(1)]}"' if m.group(1) in names else m.group(0), svg)
    rules = "".join(f".{name}{{{style}}}" for style, name in names.items())
    head = svg.index(">") + 1
    return f"{svg[:head]}<style>{rules}</style>{svg[head:]}"


def unique_svg_ids(html: str) -> str:
    """Every id inside the page's n-th SVG prefixed with ``fn-``: two figures drawn alike give their
    clip paths and markers the same ids (matplotlib's ids are hashes of the content), which repeat
    in one page otherwise (501 did)."""
    count = [0]

    def one(match: re.Match) -> str:
        count[0] += 1
        prefix = f"f{count[0]}-"
        svg = _ID.sub(lambda m: f' id="{prefix}{m.group(1)}"', match.group(0))
        return _REFERENCE_PLACE.sub(lambda m: f"{m.group(1)}#{prefix}{m.group(2)}", svg)

    html = re.sub(r"<svg\b.*?</svg>", one, html, flags=re.S)
    return _class_rules_once(html)


_SVG_CLASS_RULES = re.compile(r"(<svg\b[^>]*>)<style>((?:\.s[0-9a-f]{7}\{[^{}]*\})+)</style>")


def _class_rules_once(html: str) -> str:
    """The class rules of every SVG (``_styles_as_classes``) once, in the page's head: a style sheet
    inside an inline SVG applies to the whole page anyway, and a class is named by the hash of its
    style, so the same name is the same rule in every figure (they were 130 kB of a 2 MB page)."""
    rules: dict[str, None] = {}

    def lift(m: re.Match) -> str:
        for rule in re.findall(r"\.s[0-9a-f]{7}\{[^{}]*\}", m.group(2)):
            rules.setdefault(rule)
        return m.group(1)

    body = _SVG_CLASS_RULES.sub(lift, html)
    head = body.find("</head>")
    if not rules or head < 0:
        return html
    return f"{body[:head]}<style>{''.join(rules)}</style>{body[head:]}"


def to_png(fig, dpi: int = 120) -> bytes:
    options = _prepare(fig)
    options.setdefault("bbox_inches", "tight")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, **options)
    return buf.getvalue()


def _colors(n: int):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.95, max(n, 1))]


def _label(m) -> str:
    t = m.metadata.get("temperature_C")
    step = m.metadata.get("step_name")
    if t is not None:
        return f"{t:.1f} °C"
    return str(step or m.metadata.get("specimen_name") or m.kind)


KIND_WORDS = {
    "dma.frequency_sweep": "DMA frequency sweeps", "dma.temperature_sweep": "DMA temperature sweep",
    "dma.strain_sweep": "DMA strain sweep", "quasistatic.stress_strain": "Quasi-static stress against strain",
    "friction.run": "Friction force against time", "indentation.timeseries": "Indentation against time",
    "wetting.wilhelmy": "Wilhelmy force against immersion depth", "wetting.contact_angles": "Contact angles per liquid",
    "surface.profile": "Surface profile", "thermal.frames": "Infrared frames",
}


def input_section(input_id: str, measurements: list) -> ReportSection:
    """A plot of the canonical columns of one input file's measurements and their metadata."""
    kinds = sorted({m.kind for m in measurements})
    figures: list[tuple[str, Any]] = []
    for kind in kinds:
        ms = [m for m in measurements if m.kind == kind]
        fig = _plot_kind(kind, ms)
        if fig is not None:
            figures.append((f"{KIND_WORDS.get(kind, kind)} in input {input_id} ({len(ms)} measurement"
                            f"{'s' if len(ms) != 1 else ''})", fig))
    first = measurements[0]
    prov = first.provenance
    rows = [("file", prov.path if prov else "?"), ("sha256", prov.sha256 if prov else "?"),
            ("reader", f"{prov.reader} {prov.reader_version}" if prov else "?"),
            ("measurements", f"{len(measurements)} ({', '.join(kinds)})"),
            ("rows", str(sum(m.n_rows for m in measurements)))]
    for key, value in first.metadata.items():
        if key in ("original_columns",):
            continue
        rows.append((key, _short(value)))
    notes = sorted({n for m in measurements for n in m.notes})
    if notes:
        rows.append(("reader notes", "; ".join(notes)))
    from html import escape

    from labfric.report.headline import column_label

    # metadata keys as words with units ('test_speed_m_s' -> 'test speed (m/s)')
    table = "".join(f"<tr><th>{escape(column_label(str(k)))}</th><td>{escape(str(v))}</td></tr>" for k, v in rows)
    html = f"<table class='meta'>{table}</table>"
    if len(measurements) > 1:
        temps = [m.metadata.get("temperature_C") for m in measurements]
        if any(t is not None for t in temps):
            html += "<p>Temperatures: " + ", ".join("?" if t is None else f"{t:.1f}" for t in temps) + " °C</p>"
    return ReportSection(title=f"Input {input_id}", html=html, figures=figures, order=900)


def _short(value: Any, limit: int = 160) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    text = str(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _plot_kind(kind: str, ms: list):
    if kind == "dma.frequency_sweep":
        return _dma(ms, "frequency_Hz", "frequency (Hz)", logx=True)
    if kind == "dma.strain_sweep":
        return _dma(ms, "strain", "strain amplitude (-)", logx=True)
    if kind == "dma.temperature_sweep":
        return _dma(ms, "temperature_C", "temperature (°C)", logx=False)
    if kind == "thermal.frames":
        return _thermal(ms[0])
    spec = {
        "quasistatic.stress_strain": ("strain", "stress_Pa", "strain (-)", "nominal stress (MPa)", 1e-6),
        "friction.run": ("time_s", "friction_force_N", "time (s)", "friction force (N)", 1.0),
        "indentation.timeseries": ("time_s", "indentation_m", "time (s)", "indentation (µm)", 1e6),
        "wetting.wilhelmy": ("depth_m", "force_N", "depth (m)", "force (mN)", 1e3),
        "surface.profile": ("x_m", "z_m", "x (m)", "z (µm)", 1e6),
    }.get(kind)
    if kind == "wetting.contact_angles":
        return _angles(ms)
    if spec is None:
        spec = _registered_view(kind)
    if spec is None:
        return None
    x, y, xl, yl, scale = spec
    fig, ax = new_figure()
    for m, c in zip(ms, _colors(len(ms))):
        if x in m.data and y in m.data:
            ax.plot(m.data[x].to_numpy(), m.data[y].to_numpy() * scale, lw=0.8, color=c, label=_label(m))
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    if 1 < len(ms) <= 12:
        ax.legend(fontsize=7)
    return fig


def _registered_view(kind: str):
    """The default plot of a kind a plugin registered (``Kind.view``): y against x, labelled with
    the columns' units."""
    from labfric.measurement import KINDS

    record = KINDS.get(kind)
    if record is None or record.view is None:
        return None
    x, y = record.view
    units = dict(record.columns + record.optional)
    return x, y, f"{x} ({units.get(x) or '-'})", f"{y} ({units.get(y) or '-'})", 1.0


def _dma(ms: list, x: str, xlabel: str, logx: bool):
    fig, (ax1, ax2) = new_figure(9.0, 3.8, ncols=2)
    for m, c in zip(ms, _colors(len(ms))):
        d = m.data
        ax1.plot(d[x], d["storage_modulus_Pa"], "o-", ms=2.5, lw=0.8, color=c, label=_label(m))
        ax1.plot(d[x], d["loss_modulus_Pa"], "s--", ms=2.0, lw=0.6, color=c)
        ax2.plot(d[x], d["tan_delta"], "o-", ms=2.5, lw=0.8, color=c)
    for ax in (ax1, ax2):
        ax.set_xlabel(xlabel)
        if logx:
            ax.set_xscale("log")
    ax1.set_yscale("log")
    ax1.set_ylabel("G' (solid), G'' (dashed) (Pa)" if ms[0].metadata.get("modulus", "G") == "G"
                   else "E' (solid), E'' (dashed) (Pa)")
    ax2.set_ylabel("tan δ")
    if 1 < len(ms) <= 24:
        ax1.legend(fontsize=6, ncol=2)
    return fig


def _angles(ms: list):
    import pandas as pd

    data = pd.concat([m.data for m in ms], ignore_index=True)
    fig, ax = new_figure(5.0, 3.2)
    groups = data.groupby("liquid")["theta_deg"]
    names = list(groups.groups)
    means = [groups.get_group(n).mean() for n in names]
    stds = [groups.get_group(n).std(ddof=1) if len(groups.get_group(n)) > 1 else 0.0 for n in names]
    ax.bar(range(len(names)), means, yerr=stds, color="#4a7ab5", capsize=3)
    ax.set_xticks(range(len(names)), names, rotation=20)
    ax.set_ylabel("contact angle (°)")
    return fig


def _thermal(m):
    frames = m.arrays.get("frames")
    if frames is None or frames.ndim != 3 or frames.shape[0] == 0:
        return None
    fig, (ax1, ax2) = new_figure(9.0, 3.6, ncols=2)
    im = ax1.imshow(frames[-1], cmap="inferno")
    fig.colorbar(im, ax=ax1, label="°C")
    ax1.set_title("last frame", fontsize=9)
    t = m.data["time_s"].to_numpy() if "time_s" in m.data else np.arange(frames.shape[0])
    ax2.plot(t, frames.reshape(frames.shape[0], -1).max(axis=1), "o-", ms=3)
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("max temperature (°C)")
    return fig


def temperature_colours(temps):
    """(colour map, norm) that give each isotherm temperature (degC) its colour, cold blue to hot red."""
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    norm = Normalize(vmin=min(temps), vmax=max(temps) if max(temps) > min(temps) else min(temps) + 1)
    return colormaps["turbo"], norm


def temperature_colorbar(fig, ax, cmap, norm, label: str = "isotherm temperature (°C)") -> None:
    """The colour bar of ``temperature_colours`` beside ``ax``."""
    from matplotlib.cm import ScalarMappable

    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label=label)
