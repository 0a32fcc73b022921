"""The fast subset of ``labfric bench stability`` (the material-model and solver modules): every
case as expected against its truth, and the suite's summary line."""

from __future__ import annotations

import pytest

from labfric.bench import Table, case_summary


@pytest.fixture(scope="module")
def quick_tables():
    from labfric.benchmarks import stability_contact, stability_models

    return stability_models.run(quick=True) + stability_contact.run(quick=True)


def test_every_fast_case_is_as_expected(quick_tables):
    failed = [(t.title, r[0], r[3]) for t in quick_tables for r in t.rows if not r[t.columns.index("as_expected")]]
    assert not failed, failed
    assert sum(len(t.rows) for t in quick_tables) >= 40


def test_cases_name_what_was_fed_expected_and_what_came_out(quick_tables):
    for t in quick_tables:
        assert t.columns == ["case", "fed", "expected", "outcome", "error", "time_s", "as_expected"]
        for row in t.rows:
            assert row[0] and row[1] and row[2] and row[3] and row[5] >= 0.0


def test_summary_counts_every_case_table():
    a = Table("a", ["case", "as_expected"], [["x", True], ["y", False]])
    b = Table("b", ["case", "as_expected"], [["z", True]])
    other = Table("timings", ["n", "time_s"], [[1, 0.1]])
    counts = Table("readers", ["reader", "mutation", "cases", "unexpected"], [["ares", "nan", 10, 1], ["zwick", "inf", 5, 0]])
    summary = case_summary([a, other, b])
    assert summary.render() == "3 cases, 2 as expected"
    assert case_summary([a, counts, b]).render() == "18 cases, 16 as expected"
    assert summary.to_json()["rows"] == [{"cases": 3, "as_expected": 2}]
    assert case_summary([other]) is None


def test_the_suite_ends_with_its_summary_line(quick_tables):
    summary = case_summary(quick_tables)
    n = sum(len(t.rows) for t in quick_tables)
    assert summary.render() == f"{n} cases, {n} as expected"
