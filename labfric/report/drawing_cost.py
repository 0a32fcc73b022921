"""What a first report's drawing costs, section by section and figure by figure: the report of a
finished run (its results.json and results store) drawn again in this one process with the
fragment cache off, as a drawing worker draws it (matplotlib warmed first, what was made before
frozen, the garbage collector off but once per ``page.COLLECT_EVERY_SECTIONS`` sections), with the
CPU time (``time.process_time``) of every section and of every figure's ``to_svg`` (the measuring
pass, the drawing, the compacting); with ``--cprofile`` the functions that cost most as well.

    python -m labfric.report.drawing_cost OUT/results.json [--top 10] [--cprofile] [--only STEP ...]

Nothing is written: the page is not assembled, the fragment cache is neither read nor filled. The
figures are the CPU of one process; the first report spreads the sections over the drawing workers
(``LABFRIC_REPORT_WORKERS``), whose CPU adds up to about the same, and on a machine shared with
other work the CPU time of the same drawing varies by a fifth or more: compare code in turns.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Drawn:
    """One section drawn: its CPU seconds, those of its figures' ``to_svg``, its figures' captions
    with their CPU seconds and SVG sizes."""

    name: str
    cpu_s: float
    svg_cpu_s: float
    figures: list[tuple[str, float, int]] = field(default_factory=list)


def draw_every_section(view, reg, only: list[str] | None = None, profiler=None) -> list[Drawn]:
    """Every section of ``view`` drawn here (``only``: the steps and inputs by name), in plan order."""
    import gc

    import labfric.report.figures as figures
    from labfric.report.page import _draw_collecting, warm_matplotlib

    warm_matplotlib()  # as before the workers fork: not part of any section's cost
    jobs = [("step", s, s.name) for s in view.steps if not s.is_read and s.result is not None]
    jobs += [("input", i, f"input {i.id}") for i in view.inputs if i.measurements]
    if only:
        jobs = [job for job in jobs if job[2] in only or job[2].removeprefix("input ") in only]
    timed: list[tuple[float, int]] = []
    original = figures.to_svg

    def to_svg(fig):
        t0 = time.process_time()
        svg = original(fig)
        timed.append((time.process_time() - t0, len(svg)))
        return svg

    drawn = []
    figures.to_svg = to_svg  # sections.py looks it up here at each figure
    # as in a drawing worker: what the parent made before the fork frozen (page.draw_sections), the
    # collector off, the garbage collected once per COLLECT_EVERY_SECTIONS sections
    collecting = gc.isenabled()
    gc.freeze()
    gc.disable()
    try:
        for kind, obj, name in jobs:
            first, t0 = len(timed), time.process_time()
            if profiler is not None:
                profiler.enable()
            items = _draw_collecting((reg, kind, obj))
            if profiler is not None:
                profiler.disable()
            cpu = time.process_time() - t0
            captions = [c for item in items for c in re.findall(r"<figcaption>(.*?)</figcaption>", item["html"])]
            mine = timed[first:]
            drawn.append(Drawn(name, cpu, sum(t for t, _ in mine),
                               [(caption, t, size) for caption, (t, size) in zip(captions, mine)]))
    finally:
        figures.to_svg = original
        gc.unfreeze()
        if collecting:
            gc.enable()
    return drawn


def cost_lines(drawn: list[Drawn], top: int = 10) -> list[str]:
    """The costliest sections and figures, as lines to print."""
    from html import unescape

    total = sum(d.cpu_s for d in drawn)
    n_figures = sum(len(d.figures) for d in drawn)
    lines = [f"{len(drawn)} sections, {n_figures} figures: {total:.2f} s CPU, of which "
             f"{sum(d.svg_cpu_s for d in drawn):.2f} s in to_svg (the rest: the sections' own code, "
             "building the figures)", "", f"the {top} costliest sections (CPU s, of which to_svg, figures):"]
    for d in sorted(drawn, key=lambda d: -d.cpu_s)[:top]:
        lines.append(f"  {d.cpu_s:6.3f}  {d.svg_cpu_s:6.3f}  {len(d.figures):2d}  {d.name}")
    lines += ["", f"the {top} costliest figures (to_svg CPU s, SVG kB, section: caption):"]
    figs = [(t, size, d.name, unescape(caption)) for d in drawn for caption, t, size in d.figures]
    for t, size, name, caption in sorted(figs, key=lambda f: -f[0])[:top]:
        lines.append(f"  {t:6.3f}  {size / 1000:5.0f}  {name}: {caption[:90]}")
    return lines


def main(argv: list[str] | None = None) -> int:
    import warnings

    from labfric.errors import LabfricError
    from labfric.registry import build_registry
    from labfric.report.view import view_of_results_json

    parser = argparse.ArgumentParser(prog="python -m labfric.report.drawing_cost", description=__doc__.split("\n\n")[0])
    parser.add_argument("results", help="the results.json of a finished run (its store beside it)")
    parser.add_argument("--top", type=int, default=10, help="how many sections, figures and functions to list")
    parser.add_argument("--cprofile", action="store_true", help="also the functions that cost most (cProfile)")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these steps or inputs")
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reg = build_registry()
        try:
            view = view_of_results_json(Path(args.results), reg)
        except LabfricError as exc:  # a file that is not a run's results.json: one line, exit code 2
            print(f"labfric: error: {exc.one_line()}", file=sys.stderr)
            return exc.exit_code
        view.cache_dir = None  # every section drawn, nothing cached
        profiler = None
        if args.cprofile:
            import cProfile

            profiler = cProfile.Profile()
        drawn = draw_every_section(view, reg, args.only, profiler)
    print("\n".join(cost_lines(drawn, args.top)))
    if profiler is not None:
        import pstats

        print(f"\nthe {args.top} functions that cost most inside them (cProfile: its own overhead about doubles "
              "the times above)")
        stats = pstats.Stats(profiler, stream=sys.stdout)
        stats.sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
