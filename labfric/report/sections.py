"""The HTML of one report section: an analysis step's sections (``report_section`` hook, or a table of
its scalar values), an input's default view (``report_input_section``), their figures as inline SVG
and their tables. A figure or section that fails is replaced by a note, so one bad plot never loses
the report. This module's source is part of every fragment key: editing it redraws every section.
"""

from __future__ import annotations

import re
from html import escape
from typing import Any

from labfric import __version__
from labfric.analysis import ReportSection, Result
from labfric.report.cache import code_hash
from labfric.report.headline import column_label, format_number, one_unit_spelling, words
from labfric.report.view import InputView, StepView


#: change when the HTML of a section changes, so cached fragments of older labfric are not reused
REPORT_FORMAT = "6"


def cell_text(value: Any) -> str:
    return format_number(value)


def _column_formatter(values: list) -> Any:
    """One number format for a whole column: fixed with 4 significant digits when every value is
    between 1e-3 and 1e5, else scientific for all."""
    nums = [v for v in values if isinstance(v, float) and v == v and v not in (float("inf"), float("-inf"))]
    if nums and all(v == 0 or 1e-3 <= abs(v) < 1e5 for v in nums):
        return lambda v: format_number(v) if isinstance(v, float) else cell_text(v)
    return lambda v: (f"{v:.3e}" if isinstance(v, float) and v == v else cell_text(v))


def html_table(frame, max_rows: int = 60) -> str:
    rows = frame.head(max_rows)
    head = "".join(f"<th>{escape(column_label(str(c)))}</th>" for c in rows.columns)
    columns = [rows[c].tolist() for c in rows.columns]
    formats = [_column_formatter(col) for col in columns]
    body = []
    for r in range(len(rows)):
        cells = []
        for col, fmt in zip(columns, formats):
            v = col[r]
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            text = escape(fmt(v) if num else ("" if v is None else str(v)))
            cells.append(f"<td class='num'>{text}</td>" if num else f"<td>{text}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = f"<p>({len(frame) - max_rows} more rows in results.xlsx)</p>" if len(frame) > max_rows else ""
    return f"<div class='tablewrap'><table><tr>{head}</tr>{''.join(body)}</table></div>{more}"


def caption_in_words(caption: str, captions: dict[str, str] | None = None) -> str:
    """A figure id ('tan_delta_peak') becomes the analysis' caption for it, else words; a caption
    that is already words is kept."""
    caption = one_unit_spelling(caption)
    if " " not in caption.strip():
        return (captions or {}).get(caption) or words(caption)
    return caption


def _figure_html(caption: str, fig: Any, captions: dict[str, str] | None = None) -> str:
    from labfric.report.figures import to_svg

    caption = caption_in_words(caption, captions)
    try:
        svg = fig if isinstance(fig, str) else to_svg(fig)
    except Exception as exc:
        return f"<p class='warn'>figure {escape(caption)} could not be drawn: {escape(str(exc))}</p>"
    return (f"<figure><div class='svgwrap' role='img' aria-label='{escape(caption)}'>{svg}</div>"
            f"<figcaption>{escape(caption)}</figcaption></figure>")


def _section_body(section: ReportSection, captions: dict[str, str] | None = None) -> str:
    parts = [section.html]
    for caption, fig in section.figures:
        parts.append(_figure_html(caption, fig, captions))
    for caption, frame in section.tables:
        parts.append(f"<h3>{escape(one_unit_spelling(caption))}</h3>{html_table(frame)}")
    return "\n".join(parts)


def _as_sections(value: Any) -> list[ReportSection]:
    if value is None:
        return []
    if isinstance(value, ReportSection):
        return [value]
    return [v for v in value if isinstance(v, ReportSection)]


def _generic_section(step: str, result: Result) -> ReportSection:
    """For a result whose analysis has no report: its scalar values as a table."""
    rows = [(k, v) for k, v in result.data.items() if isinstance(v, (int, float, str)) or v is None]
    html = ("<div class='tablewrap'><table class='meta'>"
            + "".join(f"<tr><th>{escape(column_label(k))}</th><td>{escape(cell_text(v))}</td></tr>" for k, v in rows)
            + "</table></div>")
    return ReportSection(title=step, html=html, tables=list(result.tables.items()))


def anchor_id(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "-", text)



def fragment_key(*parts: Any) -> str:
    from labfric.report import figures, shortcuts
    from labfric.run.keys import make_key

    # the code that turns sections into HTML (this module, figures.py, its drawing shortcuts) is
    # part of every key
    return make_key("report-fragment", REPORT_FORMAT, __version__, code_hash(fragment_key),
                    code_hash(figures.to_svg), code_hash(shortcuts.drawing_shortcuts), *parts)


def step_sections(reg, step: StepView) -> list[dict]:
    """The rendered sections of one analysis step: [{title, order, html}] (html: the body)."""
    hook = reg.pm.hook
    result = step.result
    try:
        found = [sec for answer in hook.report_section(step=step.name, analysis=step.analysis, result=result)
                 for sec in _as_sections(answer)]
    except Exception as exc:
        found = [ReportSection(title=step.name, html=f"<p class='warn'>the report section of {escape(step.name)} "
                                                     f"failed: {escape(type(exc).__name__)}: {escape(str(exc))}</p>")]
    if not found:
        found = [_generic_section(step.name, result)]
    out = []
    for k, sec in enumerate(found):
        title = sec.title
        if step.analysis is not None and step.name != step.analysis.name and step.name not in title:
            title = f"{title} — step {step.name}"  # two steps of one analysis stay apart
        body = ""
        if k == 0 and result.warnings:
            # each warning once per step, in its first section (and in the summary); one the
            # section itself lists (hysteresis' notes) is not repeated above it
            listed = sec.html or ""
            body = "".join(f"<li>{escape(w)}</li>" for w in dict.fromkeys(result.warnings)
                           if escape(w) not in listed and w not in listed)
            body = f"<ul class='warn'>{body}</ul>" if body else ""
        captions = getattr(step.analysis, "captions", None)
        out.append({"title": title, "order": sec.order, "html": body + _section_body(sec, captions)})
    return out


def input_sections(reg, inp: InputView) -> list[dict]:
    try:
        sec = reg.pm.hook.report_input_section(input_id=inp.id, measurements=inp.measurements)
    except Exception as exc:
        sec = ReportSection(title=f"Input {inp.id}", order=900,
                            html=f"<p class='warn'>could not show this input: {escape(str(exc))}</p>")
    if sec is None:
        return []
    return [{"title": sec.title, "order": sec.order, "html": _section_body(sec)}]
