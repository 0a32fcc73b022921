"""The house rules of the code base, checked by walking every module's imports with ``ast``:
no import cycle between labfric modules, and no import across the walls the package docstrings
draw (README "Architecture"):

- core (``labfric/*.py`` and its packages ``run``, ``report``, ``registry``, ``export``, ``bench``,
  ``labfric.data``) imports neither the models, the solver, the plugins, the readers nor the
  benchmark and sample generators (the registry and ``labfric.bench`` find plugins and benchmark
  modules by name at run time);
- inside the core: the contracts (``analysis``, ``measurement``, ``reader``, ``units``, ``errors``,
  ``hookspecs``, ``fsutil``) import none of the packages; ``registry`` imports no ``run``, ``report``
  or ``cli``; the ``report`` is fed a run's outcome: of ``run`` it imports only the data it is
  given (``run.plan`` step types, ``run.outcome``, ``run.keys``, ``run.store``), never the executor,
  the execution or the runner; ``run`` and ``report`` never import the ``cli``;
- ``labfric.models`` imports only the core's errors, units and data tables, and other models;
- ``labfric.contact`` imports the core's errors, data, units, readers and registry (for measured
  profiles), its worker pools (``labfric.processes``), the materials it is given
  (``labfric.models.viscoelastic``: the Prony series; ``labfric.models.hyperelastic``: the Yeoh
  energy of the finite-strain solver, so that a material has one home in the models and the
  solver only takes it, review E3) and itself; no other model (fits, mastering, the readers'
  numerics) reaches the solver;
- a reader (``instruments/``: a file, or a folder when it outgrows one) imports the core, the models
  and its own folder, never another reader, a plugin or the solver;
- an analysis plugin (``plugins/``) imports the core, the models and the solver, never another
  plugin or a reader: what two plugins share lives in the models.

Every import counts, also those inside functions (a deferred import is still a dependency).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# where each package of the labfric namespace lives in the repository (pyproject's package-dir)
FOLDERS = {"labfric": ROOT / "labfric", "labfric.plugins": ROOT / "plugins",
           "labfric.instruments": ROOT / "instruments"}

CORE_FOR_MODELS = {"labfric.errors", "labfric.units", "labfric.data"}
CORE_FOR_CONTACT = CORE_FOR_MODELS | {"labfric.reader", "labfric.registry", "labfric.measurement",
                                      "labfric.processes", "labfric.run.processes"}

#: the models the solver may import: the material objects it takes (the Prony series, and the Yeoh
#: energy of the finite-strain FE, which lives in models.hyperelastic beside its fit: one home per
#: material, review E3); the package itself for its ``__init__``
MODELS_FOR_CONTACT = {"labfric.models", "labfric.models.viscoelastic", "labfric.models.hyperelastic"}


def module_files() -> dict[str, Path]:
    out = {}
    for package, folder in FOLDERS.items():
        for path in folder.rglob("*.py"):
            rel = path.relative_to(folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            if package == "labfric" and parts and parts[0] in ("plugins", "instruments"):
                continue
            out[".".join([package, *parts])] = path
    return out


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            # 'from labfric.models import tts' imports the module labfric.models.tts
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target.startswith("labfric") and target != name:
                found.add(target)
    return found


def graph() -> dict[str, set[str]]:
    files = module_files()
    known = set(files)
    return {name: imports_of(name, path, known) for name, path in files.items()}


def room(name: str) -> str:
    for prefix in ("labfric.models", "labfric.contact", "labfric.plugins", "labfric.instruments",
                   "labfric.benchmarks", "labfric.samplegen"):
        if name == prefix or name.startswith(prefix + "."):
            return prefix.split(".")[1]
    return "core"


def broken_rules(g: dict[str, set[str]]) -> list[str]:
    bad = []
    for source, targets in g.items():
        for target in targets:
            src, dst = room(source), room(target)
            if src == "core" and dst != "core" and not (source == "labfric.bench" and target == "labfric.benchmarks"):
                bad.append(f"{source} -> {target}: the core imports no {dst}")
            elif src == "models" and dst != "models" and target not in CORE_FOR_MODELS:
                bad.append(f"{source} -> {target}: models import only {sorted(CORE_FOR_MODELS)} and models")
            elif src == "contact" and dst != "contact" and target not in CORE_FOR_CONTACT | MODELS_FOR_CONTACT:
                bad.append(f"{source} -> {target}: the solver imports only the core's basics and the materials "
                           f"{sorted(MODELS_FOR_CONTACT)}")
            elif src == "instruments" and dst in ("plugins", "contact", "benchmarks", "samplegen"):
                bad.append(f"{source} -> {target}: a reader imports no {dst}")
            elif src == "instruments" and dst == "instruments" and target != "labfric.instruments" \
                    and target.split(".")[:3] != source.split(".")[:3]:
                bad.append(f"{source} -> {target}: a reader (a file, or a folder) imports no other reader")
            elif src == "plugins" and dst in ("instruments", "benchmarks", "samplegen"):
                bad.append(f"{source} -> {target}: a plugin imports no {dst}")
            elif src == "plugins" and dst == "plugins" and target != "labfric.plugins":
                bad.append(f"{source} -> {target}: a plugin imports no other plugin (shared numerics go to models)")
    return sorted(bad)


#: the contracts: what every plugin sees; they import no core package
CONTRACTS = {"labfric.analysis", "labfric.measurement", "labfric.reader", "labfric.units", "labfric.errors",
             "labfric.hookspecs", "labfric.fsutil"}
#: what the report may know of a run: the data of its outcome
RUN_FOR_REPORT = {"labfric.run.plan", "labfric.run.outcome", "labfric.run.keys", "labfric.run.store"}


def _in(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def core_walls(g: dict[str, set[str]]) -> list[str]:
    """The walls between the core's packages (see the module docstring)."""
    bad = []
    for source, targets in g.items():
        for target in targets:
            if room(source) != "core" or room(target) != "core":
                continue
            if source in CONTRACTS and any(_in(target, p) for p in ("labfric.run", "labfric.report",
                                                                   "labfric.registry", "labfric.cli")):
                bad.append(f"{source} -> {target}: a contract imports no core package")
            elif _in(source, "labfric.registry") and any(_in(target, p) for p in ("labfric.run", "labfric.report",
                                                                                  "labfric.cli")) \
                    and not (source == "labfric.registry.testing" and target == "labfric.run.executor"):
                bad.append(f"{source} -> {target}: the registry imports no run, report or cli")
            elif _in(source, "labfric.report") and _in(target, "labfric.run") and target not in RUN_FOR_REPORT:
                bad.append(f"{source} -> {target}: the report is fed a run's outcome; it imports only "
                           f"{sorted(RUN_FOR_REPORT)} of the run")
            elif (_in(source, "labfric.run") or _in(source, "labfric.report")) and target == "labfric.cli":
                bad.append(f"{source} -> {target}: run and report import no cli")
    return sorted(bad)


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_the_walk_sees_the_packages():
    g = graph()
    assert {"labfric.run.runner", "labfric.report.page", "labfric.registry", "labfric.models.tts", "labfric.contact.spectral", "labfric.plugins.hysteresis",
            "labfric.instruments.ares"} <= set(g)
    assert "labfric.contact" in g["labfric.plugins.hysteresis"]
    assert "labfric.contact.fe_common" in g["labfric.contact.fe_finite"]


def test_no_import_cycles():
    assert cycles(graph()) == []


def test_imports_keep_the_house_rules():
    assert broken_rules(graph()) == []


def test_the_core_packages_keep_their_walls():
    assert core_walls(graph()) == []


def test_the_core_is_packages():
    """Directly under labfric/: only the SDK face, the contracts, the cli, and one-line shims at old
    module paths (a docstring and one statement)."""
    allowed = {"__init__", "hookspecs", "errors", "units", "analysis", "measurement", "fsutil", "cli", "reader"}
    for path in sorted((ROOT / "labfric").glob("*.py")):
        if path.stem in allowed:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        body = [n for n in tree.body if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))]
        lines = {n.lineno for n in body}
        assert len(lines) == 1, f"{path.name} is a module directly under labfric/; it belongs in a package"


def test_the_checker_catches_a_wall_between_core_packages():
    g = {"labfric.report.page": {"labfric.run.executor", "labfric.run.store"},
         "labfric.analysis": {"labfric.registry"}}
    assert core_walls(g) == [
        "labfric.analysis -> labfric.registry: a contract imports no core package",
        "labfric.report.page -> labfric.run.executor: the report is fed a run's outcome; it imports only "
        f"{sorted(RUN_FOR_REPORT)} of the run"]


def test_the_checker_catches_a_cycle_and_a_broken_wall():
    g = {"labfric.a": {"labfric.b"}, "labfric.b": {"labfric.a"}, "labfric.runner": {"labfric.models.tts"}}
    assert cycles(g) == [["labfric.a", "labfric.b"]]
    assert broken_rules(g) == ["labfric.runner -> labfric.models.tts: the core imports no models"]


def test_a_reader_folder_imports_itself_but_no_other_reader():
    g = {"labfric.instruments.tribometer._reader": {"labfric.instruments.tribometer._lvm", "labfric.instruments"},
         "labfric.instruments.zwick": {"labfric.instruments.tribometer._bytes"}}
    assert broken_rules(g) == ["labfric.instruments.zwick -> labfric.instruments.tribometer._bytes: a reader "
                               "(a file, or a folder) imports no other reader"]


def test_the_solver_takes_materials_from_the_models_but_no_other_model():
    """The Yeoh energy has one home (models.hyperelastic, beside its fit), the solver only takes it;
    a fit or mastering module reaching the solver stays a broken wall."""
    g = {"labfric.contact.fe_finite.assembly": {"labfric.models.hyperelastic", "labfric.models.viscoelastic"},
         "labfric.contact.fe": {"labfric.models.tts"}}
    assert broken_rules(g) == ["labfric.contact.fe -> labfric.models.tts: the solver imports only the core's basics "
                               f"and the materials {sorted(MODELS_FOR_CONTACT)}"]
    assert "labfric.models.hyperelastic" in graph()["labfric.contact.fe_finite.assembly"]


#: the brief's sizes a lab engineer can still read in one sitting (README "Architecture")
MAX_FILE_LINES, MAX_FUNCTION_LINES = 900, 120


def _oversized(root: Path) -> list[str]:
    found = []
    for folder in ("labfric", "plugins", "instruments"):
        for path in sorted((root / folder).rglob("*.py")):
            text = path.read_text(encoding="utf-8")
            where = path.relative_to(root)
            if len(text.splitlines()) > MAX_FILE_LINES:
                found.append(f"{where}: {len(text.splitlines())} lines")
            for node in ast.walk(ast.parse(text)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    if length > MAX_FUNCTION_LINES:
                        found.append(f"{where}:{node.lineno} {node.name}: {length} lines")
    return found


def test_no_source_file_over_900_lines_and_no_function_over_120():
    assert _oversized(ROOT) == []


def test_the_size_check_catches_a_long_function(tmp_path):
    (tmp_path / "plugins").mkdir()
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES))
    (tmp_path / "plugins" / "long.py").write_text(f"def long():\n{body}\n", encoding="utf-8")
    assert _oversized(tmp_path) == [f"plugins/long.py:1 long: {MAX_FUNCTION_LINES + 1} lines"]
