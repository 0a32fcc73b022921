"""The report's SVG writing shortcuts: each gives the same bytes as the slower way it replaces.

``compact_svg`` takes matplotlib's path data of moves and lines straight from its numbers to relative
moves; the truth is the two passes it replaced, each number rounded to 0.1 pt as text (Python's
correctly rounded ``f"{v:.1f}"``), then the rounded path made relative (``relative_path_data``,
itself checked against the SVG path grammar in ``test_figures_fast.py``).
"""

from __future__ import annotations

import random

import pytest


def _two_passes(svg: str) -> str:
    """What ``compact_svg`` did to geometry before: every number rounded as text, then path data
    after a space made relative."""
    from labfric.report import figures as f

    svg = f._GEOMETRY.sub(lambda m: m.group(1) + " ".join(f._DECIMALS.sub(f._round, m.group(2)).split()) + '"', svg)
    return f._PATH_DATA.sub(lambda m: f' d="{f.relative_path_data(m.group(1))}"', svg)


def _number(rng: random.Random) -> str:
    """A coordinate as matplotlib writes it (up to 6 decimals, no trailing zeros), a third of them
    exact hundredths ending in 5 or near it: the halves where rounding 10 v in binary goes wrong."""
    kind = rng.random()
    if kind < 0.35:
        text = f"{rng.randint(-5000, 5000) / 100:.2f}"
    elif kind < 0.5:
        text = f"{rng.randint(-3000, 3000) / 10:.1f}"
    elif kind < 0.6:
        text = str(rng.randint(-300, 300))
    else:
        text = f"{rng.uniform(-500.0, 500.0):.6f}"
    text = text.rstrip("0").rstrip(".") if "." in text else text
    return "0" if text in ("-0", "") else text


def test_path_data_in_one_pass_is_the_two_passes_byte_for_byte():
    from labfric.report.figures import _GEOMETRY, _geometry, _plain_lines_relative

    rng = random.Random(11)
    halves = 0
    for _ in range(1500):
        parts = [f"{'M' if i == 0 or rng.random() < 0.1 else 'L'} {_number(rng)} {_number(rng)} \n"
                 for i in range(rng.randint(1, 10))]
        d = "".join(parts)
        halves += sum(n.endswith("5") and len(n.split(".")[-1]) == 2 for n in d.split()[1::3])
        assert _plain_lines_relative(d) is not None  # the one-pass route is the one taken
        svg = f'<path d="{d}" style="fill: none"/><use x="{_number(rng)}" y="{_number(rng)}"/>'
        assert _GEOMETRY.sub(_geometry, svg) == _two_passes(svg), d
    assert halves > 200  # the halves were there to be got wrong
    # worked by hand: 0.35, 1.05, 2.65 and -0.05 are 0.3499.., 1.0500..04, 2.6499.. and -0.0500..03 in
    # binary, so to one decimal 0.3, 1.1, 2.6, -0.1 (though 10 * 0.35 == 3.5 in floating point rounds to 4)
    assert _GEOMETRY.sub(_geometry, '<path d="M 0.35 1.05 \nL 2.65 -0.05 \n"/>') == '<path d="m.3 1.1 2.3-1.2"/>'


@pytest.mark.parametrize("d", ["M 0 324 \nL 460.8 324 \nL 460.8 0 \nz\n", "M 1 2 \nC 1.25 2.25 3.35 4 5 6 \n",
                               "M 1e-05 2 \nL 3 4 \n", "M 0 0 \nH 5 \n", "M -.55 1 \nL 2 2 \n"])
def test_other_path_data_takes_the_two_passes(d):
    from labfric.report.figures import _GEOMETRY, _geometry, _plain_lines_relative

    assert _plain_lines_relative(d) is None
    svg = f'<path d="{d}"/>'
    assert _GEOMETRY.sub(_geometry, svg) == _two_passes(svg)
