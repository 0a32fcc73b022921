"""The spectral solver against Vollebregt's CONTACT program: two viscoelastic PA6 cylinders rolling
on each other (Wang & Knothe 1993), the deck ``examples/visc_cylindr.inp`` of the public CONTACT
repository (github.com/eve70a/CONTACT) and CONTACT's own output for it,
``examples/visc_cylindr.ref_out`` at commit d431cdbd125084c79bd59df83b4ac4c63c570ac9 (CONTACT
open revision 2707, 2025-07-23). The figures below are copied from that listing by hand; the
problem's mapping (Kalker's 3-parameter model as a Prony series, the pair as one half-space of
twice the compliance, the mirrored rolling direction) is derived in
``labfric.benchmarks.fe_contact_cylinder``, whose helpers pose it.

CONTACT's grid: 99 elements of 0.16 mm, element 1 centred at x = -7.92 mm, rolling towards +x.
Per case: tau_C (s), the first and last element of the contact ("form of the contact" line) and
PMAX (MPa, the largest element pressure, 4 digits).
"""

from __future__ import annotations

import numpy as np
import pytest

from labfric.benchmarks.fe_contact_cylinder import loaded_ends_m, pressure_at, spectral_state

FIRST_CENTRE_MM, ELEMENT_MM = -7.92, 0.16

# case: (tau_C s, first contact element, last contact element, PMAX MPa), visc_cylindr.ref_out
CONTACT_REF_OUT = {
    2: (0.009, 26, 87, 78.74),
    3: (0.045, 26, 82, 84.72),
    4: (2.0, 23, 78, 85.31),
}


def _centre_mm(element: int) -> float:
    return FIRST_CENTRE_MM + ELEMENT_MM * (element - 1)


@pytest.mark.parametrize("case", sorted(CONTACT_REF_OUT))
def test_spectral_matches_contact_program_viscoelastic_cylinders(case):
    """The pressure maximum within 0.02 % of CONTACT's (labfric's pressure sampled at CONTACT's
    element centres, as CONTACT's PMAX is an element value; CONTACT prints 4 digits and its
    elastic cases sit within 1e-4 of Hertz), and both contact ends within one element (0.16 mm) of
    the centre of CONTACT's outermost contact element. A 1.6 m period (the neighbours' fields and
    the material's memory change these by < 2e-5 here; mu needs more, see the benchmark)."""
    tau_c, first, last, pmax_MPa = CONTACT_REF_OUT[case]
    state, _ = spectral_state(tau_c, period_m=1.6, spacing_m=50e-6)
    centres_mm = FIRST_CENTRE_MM + ELEMENT_MM * np.arange(99)
    # labfric's rubber enters the contact at -x, CONTACT's material at +x: mirror the grid
    sampled_MPa = pressure_at(state, -centres_mm * 1e-3).max() / 1e6
    assert sampled_MPa == pytest.approx(pmax_MPa, rel=2e-4)
    upstream_m, downstream_m = loaded_ends_m(state)
    assert -upstream_m * 1e3 == pytest.approx(_centre_mm(last), abs=ELEMENT_MM)      # leading edge
    assert -downstream_m * 1e3 == pytest.approx(_centre_mm(first), abs=ELEMENT_MM)   # trailing edge
