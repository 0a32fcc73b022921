"""Benchmark tables end with a line saying which targets were met; quick mode leaves out the
finite-strain ladder."""

from __future__ import annotations

from labfric.bench import Table


def test_every_table_ends_with_its_targets():
    t = Table("t", ["a"])
    t.add(1.0)
    assert t.render().splitlines()[-1] == "targets: none set for this table"
    t.target("under 2 s", True, "1.2 s")
    t.target("within 1 %", False, "3 %")
    t.target("memory", None)
    assert t.render().splitlines()[-1] == ("targets: met: under 2 s (1.2 s) | not met: within 1 % (3 %) | "
                                           "not measured: memory")
    assert t.to_json()["targets"][1] == {"goal": "within 1 %", "met": False, "measured": "3 %"}


def test_quick_mode_never_runs_the_finite_strain_ladder(monkeypatch):
    import labfric.benchmarks.fe_finite as fe_finite

    def must_not_run(quick=False):
        raise AssertionError("the finite-strain thesis ladder ran in quick mode")

    monkeypatch.setattr(fe_finite, "thesis_table", must_not_run)
    monkeypatch.setattr(fe_finite, "static_table", lambda quick=False: Table("static", ["x"]))
    monkeypatch.setattr(fe_finite, "small_strain_table", lambda quick=False: Table("small", ["x"]))
    assert [t.title for t in fe_finite.run(quick=True)] == ["static", "small"]
