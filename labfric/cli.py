"""The ``labfric`` command line (contract: docs/cli_contract.md).

Exit codes, the same for the same failure in every command (docs/cli_contract.md, "Exit codes"):
0 success, 2 bad input or bad usage (one line on stderr naming the file and what was expected; a
scene step that failed on its input), 1 internal failure (a plugin's bug, named with its origin;
a scene step that failed so), 130 interrupted (Ctrl-C). ``--debug`` also prints the traceback, the
exit code stays. Heavy modules are imported inside the commands, so ``labfric --help`` answers at once.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
import warnings
from pathlib import Path

from labfric import __version__

EPILOG = """\
examples:
  labfric demo                                  run the bundled sample scene, write a report
  labfric read sample.txt --json                what a file holds (reader, kind, columns, metadata)
  labfric read sample.txt --csv sweeps.csv      the data in canonical SI columns
  labfric analyze mastering sweeps.txt --json   one analysis on one or more files
  labfric run scene.toml --plan                 what a scene would compute
  labfric run scene.toml --out results/         compute it; report.html, results.xlsx, results.json
  labfric report out/results.json               rebuild report.html and results.xlsx, computing nothing
  labfric export abaqus out/results.json        Abaqus material card (Yeoh + Prony) from the fits
  labfric plugins                               every reader and analysis, and where it came from
  labfric bench visco                           run time against error of the numerical methods
  labfric new-plugin mylog --kind reader        write a reader plugin, a sample file and its test

plugins: built-ins first, then installed packages (entry-point group 'labfric'), then each
--plugins-dir DIR, then the folders of LABFRIC_PLUGINS_DIR (a path list). A plugin that fails
to load is reported as a warning and skipped.
"""


def _key_values(items: list[str] | None, what: str) -> dict[str, str]:
    from labfric.errors import UsageError

    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--{what} {item!r}: expected KEY=VALUE")
        key, value = item.split("=", 1)
        if not key.strip():
            raise UsageError(f"--{what} {item!r}: empty KEY")
        out[key.strip()] = value.strip()
    return out


def _common(dest_suffix: str) -> argparse.ArgumentParser:
    # the global options are accepted before and after the command; separate destinations keep
    # argparse's subcommand defaults from wiping what was given before the command
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--plugins-dir", action="append", default=[], metavar="DIR", dest=f"plugins_dir{dest_suffix}",
                        help="also load every *.py plugin in DIR (repeatable)")
    common.add_argument("--debug", action="store_true", dest=f"debug{dest_suffix}",
                        help="show the Python traceback of an error")
    return common


def build_parser() -> argparse.ArgumentParser:
    common = _common("")

    p = argparse.ArgumentParser(
        prog="labfric", parents=[_common("_global")],
        description="labfric: rubber friction laboratory analysis - instrument files to material models, "
                    "friction predictions and a report.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"labfric {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    d = sub.add_parser("demo", parents=[common], help="run the bundled sample scene end to end",
                       description="Run the bundled sample scene (sample_data/scene.toml) and print the report's path.")
    d.add_argument("--out", default="labfric-demo", metavar="DIR", help="output folder (default labfric-demo)")

    pl = sub.add_parser("plugins", parents=[common], help="list readers and analyses and their origin")
    pl.add_argument("--json", action="store_true", help="print a JSON list")

    r = sub.add_parser("read", parents=[common], help="read one instrument file",
                       description="Read an instrument export (the reader is detected from its first bytes).")
    r.add_argument("file", metavar="FILE")
    r.add_argument("--reader", metavar="NAME", help="use this reader instead of detecting one")
    r.add_argument("--option", action="append", metavar="KEY=VALUE", help="reader option (repeatable)")
    r.add_argument("--json", action="store_true", help="print the measurements' summary as JSON")
    r.add_argument("--csv", metavar="OUT.csv", help="write the data in canonical SI columns")

    a = sub.add_parser("analyze", parents=[common], help="run one analysis",
                       description="Run one analysis. An INPUT is an instrument file, the JSON result of an "
                                   "earlier analysis, or a plain CSV table.")
    a.add_argument("name", metavar="NAME")
    a.add_argument("inputs", nargs="*", metavar="INPUT")
    a.add_argument("--param", action="append", metavar="KEY=VALUE", help="analysis parameter (repeatable)")
    a.add_argument("--reader", metavar="NAME", help="reader for the instrument files")
    a.add_argument("--option", action="append", metavar="KEY=VALUE", help="reader option (repeatable)")
    a.add_argument("--json", action="store_true", help="print the result as one JSON object")
    a.add_argument("--out", metavar="DIR", help="also write the result, its tables (CSV) and figures there")

    rn = sub.add_parser("run", parents=[common], help="run a scene (TOML)",
                        description="Compute what a scene's outputs need (reusing stored results) and write "
                                    "report.html, results.xlsx and results.json.")
    rn.add_argument("scene", metavar="SCENE.toml")
    rn.add_argument("--out", metavar="DIR", help="output folder (default: the scene's [outputs] dir, else ./labfric-out)")
    rn.add_argument("--only", nargs="+", metavar="RESULT", help="compute only these results (and what they need)")
    rn.add_argument("--plan", action="store_true", help="print the steps without running them")
    rn.add_argument("--json", action="store_true", help="print results.json to stdout as well")
    rn.add_argument("--store", metavar="PATH", help="results store (SQLite file); default OUT/labfric-store.sqlite")
    rn.add_argument("--no-report", action="store_true", help="skip report.html and results.xlsx")
    rn.add_argument("--jobs", type=int, metavar="N", help="processes for independent steps (default: the machine's "
                                                          "cores; 1 = one after the other in this process)")
    rn.add_argument("--scheduler", metavar="ADDRESS", help="run the steps on a Dask cluster: tcp://HOST:PORT, or "
                                                           "'local' for an in-process cluster (labfric[cluster])")

    np_ = sub.add_parser("new-plugin", parents=[common], help="write a working one-file plugin with a sample and a test",
                         description="Write a reader or analysis plugin (NAME.py), a sample file it reads and a "
                                     "pytest test of it into DIR; --package makes an installable package instead.")
    np_.add_argument("name", metavar="NAME")
    np_.add_argument("--kind", choices=("reader", "analysis"), required=True)
    np_.add_argument("--dir", default=".", metavar="DIR", help="where to write (default: the current folder)")
    np_.add_argument("--package", action="store_true",
                     help="an installable package (pyproject.toml with the labfric entry point) in DIR/NAME")

    rp = sub.add_parser("report", parents=[common], help="rebuild report.html and results.xlsx from results.json",
                        description="Rebuild report.html and results.xlsx from a scene run's results.json, without "
                                    "recomputing (tables and figures come from the results store when it is still there).")
    rp.add_argument("results", metavar="RESULTS.json")
    rp.add_argument("--out", metavar="DIR", help="output folder (default: the folder of RESULTS.json)")

    ex = sub.add_parser("export", parents=[common], help="material cards for FE programs",
                        description="Write a file for another program from the fits of a run: FORMAT abaqus "
                                    "gives *HYPERELASTIC, YEOH and *VISCOELASTIC, TIME=PRONY blocks; plugins add "
                                    "formats (register_exporters; labfric plugins lists them).")
    ex.add_argument("format", metavar="FORMAT", help="an export format: abaqus, or one a plugin adds")
    ex.add_argument("results", metavar="RESULTS.json", help="a scene's results.json, or the JSON of one analysis")
    ex.add_argument("--out", metavar="FILE.inp", help="write the card there (default: print it)")
    ex.add_argument("--name", metavar="NAME", help="material name (default: the scene's material name)")
    ex.add_argument("--hyperelastic", metavar="STEP", help="the step of the Yeoh fit when there are several")
    ex.add_argument("--prony", metavar="STEP", help="the step of the Prony series when there are several")

    b = sub.add_parser("bench", parents=[common], help="run-time-versus-error benchmarks",
                       description="Print run time against error of the numerical methods.")
    b.add_argument("suites", nargs="*", metavar="SUITE")
    b.add_argument("--json", action="store_true")
    b.add_argument("--quick", action="store_true", help="the small configurations only")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.plugins_dir = list(getattr(args, "plugins_dir_global", [])) + list(getattr(args, "plugins_dir", []))
    args.debug = bool(getattr(args, "debug_global", False) or getattr(args, "debug", False))
    debug = args.debug or bool(os.environ.get("LABFRIC_DEBUG"))
    if not args.command:
        parser.print_help()
        return 0
    # --debug reaches the executor and its workers through the environment, for this command only
    # (main() is also called in-process by tests and scripts: the switch must not outlive it)
    before = os.environ.get("LABFRIC_DEBUG")
    if debug:
        os.environ["LABFRIC_DEBUG"] = "1"
    try:
        return _main(args, debug)
    finally:
        if before is None:
            os.environ.pop("LABFRIC_DEBUG", None)
        else:
            os.environ["LABFRIC_DEBUG"] = before


def _main(args, debug: bool) -> int:
    _route_warnings()
    from labfric.errors import INTERRUPTED_EXIT_CODE, LabfricError

    try:
        return int(COMMANDS[args.command](args) or 0)
    except LabfricError as exc:
        if debug:
            traceback.print_exc()
        print(f"labfric: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        # quietly: no traceback (the pool's workers ignore SIGINT and are stopped by the executor)
        print("labfric: interrupted", file=sys.stderr)
        return INTERRUPTED_EXIT_CODE
    except BrokenPipeError:
        return 0
    except Exception as exc:
        if debug:
            traceback.print_exc()
        msg = str(exc).replace("\n", " ")
        print(f"labfric: internal error: {type(exc).__name__}: {msg}"
              + ("" if debug else " (run again with --debug for the traceback)"), file=sys.stderr)
        return 1


def _route_warnings() -> None:
    """Warnings as one line each on stderr (plugin problems, reader notes)."""

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"labfric: warning: {message}".replace("\n", " "), file=sys.stderr)

    warnings.showwarning = show
    warnings.filterwarnings("default", category=UserWarning)
    # numerical libraries' own runtime warnings are not the user's business at the CLI
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    warnings.filterwarnings("ignore", category=FutureWarning)


def _registry(args):
    from labfric.registry import build_registry

    return build_registry(plugins_dirs=args.plugins_dir)


# --- commands ------------------------------------------------------------------------------------

def cmd_plugins(args) -> int:
    reg = _registry(args)
    entries = [e.describe() for e in reg.entries()]
    if args.json:
        print(json.dumps(entries, indent=2))
        return 0
    for kind in ("reader", "analysis"):
        rows = [e for e in entries if e["type"] == kind]
        print(f"{'readers' if kind == 'reader' else 'analyses'} ({len(rows)}):")
        width = max([len(e["name"]) for e in rows] + [4])
        for e in rows:
            print(f"  {e['name']:<{width}}  {', '.join(e['kinds']) or '-'}")
            print(f"  {'':<{width}}  from {e['origin']}")
    print(f"export formats ({len(reg.exporters)}): "
          + ", ".join(f"{n} (from {e.origin})" for n, e in reg.exporters.items()))
    added = [f"{n} (from {e.origin})" for n, e in reg.kinds.items() if e.origin != "built-in"]
    print(f"measurement kinds ({len(reg.kinds)}): {len(reg.kinds) - len(added)} built in"
          + (f"; {', '.join(added)}" if added else ""))
    return 0


def cmd_read(args) -> int:
    from labfric.errors import InputError
    from labfric.fsutil import atomic_path, refuse_inputs
    from labfric.measurement import jsonable

    reg = _registry(args)
    options = _key_values(args.option, "option")
    measurements = reg.read(args.file, reader=args.reader, options=options)
    if args.csv:
        import pandas as pd

        from labfric.fsutil import check_output_file

        refuse_inputs([args.csv], [args.file])
        csv_path = Path(args.csv)
        check_output_file(csv_path, "--csv")
        kinds = sorted({m.kind for m in measurements})
        if "thermal.frames" in kinds:
            raise InputError("thermal.frames measurements have no CSV form (use --json)", args.file)
        if len(kinds) > 1:
            # measurements of several kinds stay apart: which one (0-based, in file order) and its
            # kind; the columns are the union of the kinds' canonical columns
            parts = []
            for i, m in enumerate(measurements):
                # after the canonical columns, which stay first as for one kind
                part = m.data.copy()
                part["measurement"] = i
                part["kind"] = m.kind
                parts.append(part)
            table = pd.concat(parts, ignore_index=True)
            table = table[[c for c in table.columns if c not in ("measurement", "kind")] + ["measurement", "kind"]]
        else:
            table = pd.concat([m.data for m in measurements], ignore_index=True)
        with atomic_path(args.csv) as tmp:
            table.to_csv(tmp, index=False, float_format="%.10g")
    if args.json or not args.csv:
        summaries = [jsonable(m.summary()) for m in measurements]
        if args.json:
            print(json.dumps(summaries, indent=2, ensure_ascii=False))
        else:
            for m in measurements:
                s = m.summary()
                print(f"{m.label}: {s['kind']}, {s['n_rows']} rows, columns {', '.join(s['columns'])} "
                      f"(reader {s['reader']})")
    return 0


def cmd_analyze(args) -> int:
    from labfric.fsutil import check_output_dir
    from labfric.run.single import analyze_files

    if args.out:
        check_output_dir(Path(args.out), ("result.json",))
    reg = _registry(args)
    result, analysis = analyze_files(
        reg, args.name, args.inputs, _key_values(args.param, "param"),
        reader=args.reader, options=_key_values(args.option, "option"), out=args.out)
    for w in dict.fromkeys(result.warnings):  # every one on stderr, as `labfric run` prints them,
        print(f"labfric: warning: {w}", file=sys.stderr)  # whatever stdout is piped into
    if args.json:
        print(json.dumps(result.to_json(), indent=2, ensure_ascii=False))
    else:
        from labfric.report.text import text_summary

        rows = reg.pm.hook.report_summary(step=analysis.name, analysis=analysis, result=result)
        print(text_summary(analysis, result, rows))
    return 0


def cmd_run(args) -> int:
    from labfric.run.runner import run_scene

    if args.jobs is not None and args.jobs < 1:
        from labfric.errors import UsageError

        raise UsageError(f"--jobs {args.jobs}: expected 1 or more processes")
    outcome = run_scene(_registry(args), args.scene, out=args.out, only=args.only, plan_only=args.plan,
                        store_path=args.store, report=not args.no_report, progress=True,
                        jobs=args.jobs, scheduler=args.scheduler)
    if args.plan:
        print(outcome.plan_text())
        for name, error in outcome.plan_errors.items():
            print(f"labfric: error: step {name}: {error}", file=sys.stderr)
        return 2 if outcome.plan_errors else 0
    if args.json:
        print(json.dumps(outcome.results_json, indent=2, ensure_ascii=False))
    else:
        print(f"executed: {', '.join(outcome.executed) or 'nothing'}; "
              f"cached: {', '.join(outcome.cached) or 'nothing'}")
        for path in outcome.written:
            print(path)
    return _announce(outcome)


def _announce(outcome) -> int:
    """The timing line, the steps' warnings and one line per failed step on stderr. Exit code
    as the same failure gives in ``analyze``/``read``: 1 if a step failed by a plugin's bug (or a
    lost worker), else 2 if any failed on its input, else 0."""
    from labfric.run.executor import is_internal_failure
    from labfric.run.runner import timing_line

    print(f"labfric: {timing_line(outcome)}", file=sys.stderr)
    _print_warnings(outcome)
    for name, error in outcome.failed.items():
        print(f"labfric: error: step {name} failed: {error}", file=sys.stderr)
    if outcome.failed:
        print(f"labfric: {len(outcome.failed)} step(s) failed or skipped; the others' results are written",
              file=sys.stderr)
    if any(is_internal_failure(e) for e in outcome.failed.values()):
        return 1
    return 2 if outcome.failed else 0


def _print_warnings(outcome) -> None:
    """Every warning of the run's results, one line each (also in results.json and the report):
    a model outside its range or a value in a likely wrong unit must not pass unseen."""
    outcomes = getattr(outcome, "outcomes", None)
    # in a sweep the step is named with its variant, as in the progress lines: 'hysteresis [H-CB80, 0.1 MPa]'
    named = ([(f" [{v.label or v.name}]", o) for v, o in zip(outcome.variants, outcomes)] if outcomes is not None
             else [("", outcome)])
    for variant, o in named:
        for step, result in o.results.items():
            for w in dict.fromkeys(result.warnings):
                print(f"labfric: warning: step {step}{variant}: {w}", file=sys.stderr)


def cmd_demo(args) -> int:
    from labfric.run.runner import run_scene
    from labfric.registry.sample import sample_scene

    outcome = run_scene(_registry(args), sample_scene(), out=args.out, progress=True)
    report = next((p for p in outcome.written if Path(p).name == "report.html"), None)
    print(report or args.out)
    return _announce(outcome)


def cmd_report(args) -> int:
    from labfric.report.files import rebuild_report
    from labfric.fsutil import check_output_dir

    results = Path(args.results)
    out = Path(args.out) if args.out else results.parent
    check_output_dir(out, ("report.html", "results.xlsx"))
    written, view = rebuild_report(results, out, _registry(args))
    for path in written:
        print(path)
    s = view.stats
    print(f"labfric: report {s.get('report_html_s', 0):.1f} s ({s.get('sections_rendered', 0)} sections drawn, "
          f"{s.get('sections_from_cache', 0)} from cache), workbook {s.get('workbook_s', 0):.1f} s", file=sys.stderr)
    return 0


def cmd_export(args) -> int:
    from labfric.fsutil import refuse_inputs, write_text

    exporter = _registry(args).exporter(args.format)
    card = exporter.function(Path(args.results), {"name": args.name, "hyperelastic": args.hyperelastic,
                                                  "prony": args.prony})
    if args.out:
        from labfric.fsutil import check_output_file

        out = Path(args.out)
        check_output_file(out, "--out")
        refuse_inputs([out], [args.results])
        write_text(out, card)
        print(out)
    else:
        sys.stdout.write(card)
    return 0


def cmd_bench(args) -> int:
    from labfric.bench import run_suite, suites

    names = args.suites or list(suites())
    tables = []
    for name in names:
        for table in run_suite(name, quick=args.quick):
            tables.append(table)
            if not args.json:
                print(table.render())
                print()
    if args.json:
        print(json.dumps([t.to_json() for t in tables], indent=2))
    return 0


def cmd_new_plugin(args) -> int:
    from labfric.registry.scaffold import new_plugin

    written = new_plugin(args.name, args.kind, args.dir, package=args.package)
    for path in written:
        print(path)
    folder = Path(args.dir)
    if args.package:
        print(f"next: pip install -e {folder / args.name} && pytest {folder / args.name}")
    else:
        sample = next(p for p in written if p.name.endswith("_sample.txt"))
        print(f"next: labfric --plugins-dir {folder} read {sample}   and   pytest {folder}")
    return 0


COMMANDS = {"plugins": cmd_plugins, "read": cmd_read, "analyze": cmd_analyze, "run": cmd_run,
            "demo": cmd_demo, "report": cmd_report, "export": cmd_export, "bench": cmd_bench,
            "new-plugin": cmd_new_plugin}


if __name__ == "__main__":
    sys.exit(main())
