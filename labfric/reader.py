"""The reader contract, and the text-handling helpers every instrument reader needs.

A reader is one file in ``instruments/`` (or a lab member's plugin file): a subclass of
``Reader`` returned from the ``register_readers`` hook. The core computes the provenance
(path, sha256, reader name and version) and validates the canonical columns, so a reader
only turns bytes into measurements.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
from pathlib import Path
from typing import Any, ClassVar

from labfric.errors import InputError

#: Tokens that instruments write for "no reading" (over range, sensor off).
OVER_RANGE_TOKENS = {"+FFFFFF", "-FFFFFF", "FFFFFF", "-------", "XXXXXXX", "XXXXXX", "+++++++",
                     "-+-+-+-", "nan", "NaN", "NAN", "n/a", "N/A", "---", "--", "INF", "-INF",
                     "inf", "-inf", "Infinity", "-Infinity", "OVER", "UNDER", "#N/A", "#WERT!", "#VALUE!"}
_OVER_RANGE_RE = re.compile(r"^[+-]?(F{4,}|X{4,}|-{3,}|\+{3,})$")

HEAD_BYTES = 8192


class Reader:
    """Base class of instrument readers.

    Subclasses set ``name`` (unique, lower case), ``version``, ``kinds`` (the measurement kinds
    it may yield), ``extensions`` (a hint only: detection looks at the bytes), ``description``
    and ``options`` (option name -> help text), and implement ``sniff`` and ``read``.
    """

    name: ClassVar[str] = ""
    version: ClassVar[str] = "1"
    kinds: ClassVar[tuple[str, ...]] = ()
    extensions: ClassVar[tuple[str, ...]] = ()
    description: ClassVar[str] = ""
    options: ClassVar[dict[str, str]] = {}
    #: True for readers that take a folder (e.g. a sequence of IR frames) as one input
    reads_folders: ClassVar[bool] = False

    def sniff(self, path: Path) -> float:
        """How sure this reader is that it can read ``path``, from 0 (not mine) to 1 (certainly
        mine). Must be cheap: look at ``read_head(path)``, never parse the whole file."""
        raise NotImplementedError

    def dependencies(self, path: Path, **options: Any) -> list[Path]:
        """Other files whose content changes what ``read(path, **options)`` returns (e.g. a
        channel map beside the data file). Their hashes join the cache key of the read."""
        return []

    def read(self, path: Path, **options: Any) -> list:
        """Read ``path`` and return a list of ``Measurement`` (canonical SI columns). Raise
        ``InputError`` naming the line and what was expected when the file is not as expected."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<Reader {self.name} {self.version}>"


# ---------------------------------------------------------------------------------------------
# bytes and text
# ---------------------------------------------------------------------------------------------

def read_head(path: str | Path, n: int = HEAD_BYTES) -> bytes:
    """The first ``n`` bytes of a file (b'' for unreadable files: sniffing never raises)."""
    try:
        with open(path, "rb") as fh:
            return fh.read(n)
    except OSError:
        return b""


def decode(data: bytes) -> tuple[str, str]:
    """Text and encoding: UTF-8 (with or without BOM) first, then cp1252, then latin-1."""
    for enc in ("utf-8-sig", "cp1252"):
        try:
            return data.decode(enc), enc
        except UnicodeDecodeError:
            continue
    return data.decode("latin-1"), "latin-1"


def head_text(path: str | Path, n: int = HEAD_BYTES) -> str:
    """The first bytes decoded leniently (for sniffing); a cut multi-byte character is dropped."""
    data = read_head(path, n)
    if b"\x00" in data[:1024] and not data.startswith((b"\xff\xfe", b"\xfe\xff")):
        return ""  # binary
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        return data.decode("utf-16", errors="ignore")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if exc.start >= len(data) - 4:  # cut in the middle of a character at the end of the head
            return data[: exc.start].decode("utf-8-sig", errors="ignore")
        return data.decode("cp1252", errors="replace")


def load_text(path: str | Path) -> tuple[str, list[str]]:
    """Whole file as text and notes about the decoding; InputError for binary or empty files."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot open file ({exc.strerror})", path) from None
    if not data.strip():
        raise InputError("file is empty", path)
    notes: list[str] = []
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        text, enc = data.decode("utf-16"), "utf-16"
    else:
        if b"\x00" in data[:4096]:
            raise InputError("file is binary, expected a text export", path)
        text, enc = decode(data)
    if enc not in ("utf-8-sig", "utf-16"):
        notes.append(f"decoded as {enc} (not valid UTF-8)")
    return text, notes


def is_binary(head: bytes) -> bool:
    return b"\x00" in head[:1024] and not head.startswith((b"\xff\xfe", b"\xfe\xff"))


# ---------------------------------------------------------------------------------------------
# fields and numbers
# ---------------------------------------------------------------------------------------------

def detect_delimiter(lines: list[str], candidates: str = "\t;,") -> str | None:
    """The delimiter that splits the given (data) lines into the same number (>1) of fields most
    often. Decided before decimals are touched, so '1,5;2,5' is two fields, not four."""
    best, best_score = None, 0.0
    sample = [ln for ln in lines if ln.strip()][:50]
    if not sample:
        return None
    for d in candidates:
        counts = [len(split_fields(ln, d)) for ln in sample]
        multi = [c for c in counts if c > 1]
        if not multi:
            continue
        mode = max(set(multi), key=multi.count)
        # consistency decides; on a tie the earlier candidate wins (tab, then semicolon, then
        # comma), because a semicolon file's decimal commas also split consistently
        score = multi.count(mode) / len(sample)
        if score > best_score + 1e-9:
            best, best_score = d, score
    if best is None and any(len(ln.split()) > 1 for ln in sample):
        return " "
    return best


def split_fields(line: str, delimiter: str | None) -> list[str]:
    """Split one line, honouring double quotes; ' ' means any run of white space."""
    line = line.rstrip("\r\n")
    if delimiter is None or delimiter == " ":
        # unquote "a" but keep the double prime of G" / E"
        return [f[1:-1] if len(f) >= 2 and f[0] == f[-1] == '"' else f for f in line.split()]
    if '"' not in line:
        return [f.strip() for f in line.split(delimiter)]
    return [f.strip() for f in next(csv.reader(io.StringIO(line), delimiter=delimiter))]


_NUMBER_RE = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")


def parse_float(token: str, decimal: str = ".") -> float | None:
    """A number from an instrument's text: decimal point or comma, exponents such as '1e-007',
    leading '+' and zeros ('+01.2345'). Over-range tokens give NaN; anything else None."""
    t = token.strip().strip('"').strip()
    if not t:
        return math.nan
    if t in OVER_RANGE_TOKENS or _OVER_RANGE_RE.match(t):
        return math.nan
    if decimal == ",":
        if "." in t and "," in t:  # thousands separators: 1.234,5
            t = t.replace(".", "")
        t = t.replace(",", ".")
    elif "," in t:
        return None
    if not _NUMBER_RE.match(t):
        return None
    try:
        return float(t)
    except ValueError:
        return None


def guess_decimal(tokens: list[str]) -> str:
    """',' when numbers in the tokens use a decimal comma (and none a decimal point), else '.'."""
    comma = sum(1 for t in tokens if re.fullmatch(r"[+-]?\d+,\d+([eE][+-]?\d+)?", t.strip()))
    point = sum(1 for t in tokens if re.fullmatch(r"[+-]?\d*\.\d+([eE][+-]?\d+)?", t.strip()))
    return "," if comma > point else "."


def is_numeric_row(fields: list[str], decimal: str = ".", min_fraction: float = 0.5) -> bool:
    """At least ``min_fraction`` of the non-empty fields are numbers (over-range tokens count)."""
    values = [f for f in fields if f.strip()]
    if not values:
        return False
    numeric = sum(1 for f in values if parse_float(f, decimal) is not None)
    return numeric >= max(1, math.ceil(min_fraction * len(values)))


def parse_option_float(options: dict[str, Any], key: str, path: Path) -> float | None:
    if key not in options or options[key] in (None, ""):
        return None
    try:
        return float(options[key])
    except (TypeError, ValueError):
        raise InputError(f"option {key}={options[key]!r} is not a number", path) from None


def column_to_si(values, unit: str, expect: str, what: str, path: Path, line: int | None = None,
                 column: str | None = None, prefix: str = ""):
    """``values`` in ``unit`` converted to the SI unit ``expect``; InputError naming the file, the
    units row and the column when ``unit`` is not a unit of that quantity (``what``: 'a time
    unit', 'a unit of Pa', ...)."""
    from labfric.units import to_si

    out = to_si(values, unit, expect)
    if out is None:
        raise InputError(f"{prefix}unit {unit!r} of {column!r} is not {what}", path, line, column)
    return out


def clean_name(name: str) -> str:
    """Column name without surrounding quotes/spaces and with the unit brackets split off."""
    return name.strip().strip('"').strip()


def split_name_unit(name: str) -> tuple[str, str]:
    """'Displacement [mm]' -> ('Displacement', 'mm'); 'OUT1(mm)' -> ('OUT1', 'mm')."""
    m = re.match(r"^(.*?)\s*[\[\(]([^\]\)]*)[\]\)]\s*$", name.strip())
    if m:
        return m.group(1).strip(), m.group(2).strip()
    return name.strip(), ""


# ---------------------------------------------------------------------------------------------
# spreadsheets
# ---------------------------------------------------------------------------------------------

#: Memory a spreadsheet engine may take beyond what the process already holds: enough for any
#: real export (a few MB), far below what a damaged cell index asks for (a 16,514 x 8,204 range)
WORKBOOK_MEMORY_FLOOR = 256 * 2**20
#: Cells a sheet may span per byte of file (beyond a floor): an .xls cell record takes 6 bytes or
#: more, so a sheet spanning far more cells than the file has bytes is a damaged cell index
WORKBOOK_CELLS_PER_BYTE = 1.0
WORKBOOK_CELLS_FLOOR = 50_000
WORKBOOK_TIMEOUT_S = 60.0


def _vm_bytes() -> int:
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, AttributeError):
        return 0


def _workbook_child(path: str, max_cells: int, memory_bytes: int, conn) -> None:
    """Runs in a child process: an engine abort (python-calamine panics on some damaged files and
    aborts the whole process) or a runaway allocation ends the child, never labfric."""
    try:
        try:  # the engine's own panic message and backtrace are not the user's business
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 2)
        except OSError:
            pass
        import faulthandler

        faulthandler.disable()  # an inherited handler (pytest's) would still print the abort's traceback
        try:
            import resource

            current = _vm_bytes()
            if current:
                _, hard = resource.getrlimit(resource.RLIMIT_AS)
                limit = current + memory_bytes
                if hard != resource.RLIM_INFINITY:
                    limit = min(limit, hard)
                resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
        except (ImportError, ValueError, OSError):
            pass
        from python_calamine import CalamineWorkbook

        wb = CalamineWorkbook.from_path(path)
        sheets: dict[str, list[list]] = {}
        for name in wb.sheet_names:
            sheet = wb.get_sheet_by_name(name)
            cells = int(sheet.height) * int(sheet.width)
            if cells > max_cells:
                conn.send(("error", f"sheet {name!r} spans {sheet.height} x {sheet.width} cells, more than "
                                    f"the file's {os.path.getsize(path)} bytes can hold (a damaged cell index)"))
                return
            sheets[name] = sheet.to_python()
        conn.send(("ok", sheets))
    except MemoryError:
        conn.send(("error", "the workbook asks for more memory than its size can justify (damaged file?)"))
    except BaseException as exc:  # calamine's errors for truncated or foreign workbooks
        try:
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
        except Exception:
            pass
    finally:
        conn.close()


def read_workbook(path: str | Path, timeout_s: float = WORKBOOK_TIMEOUT_S) -> dict[str, list[list]]:
    """Every sheet of an .xls/.xlsx workbook as rows of Python values (sheet name -> rows).

    The engine runs in a child process with a memory limit (the process's own size plus
    ``WORKBOOK_MEMORY_FLOOR`` or 2000 bytes per byte of file, whichever is larger), a time limit
    and a cell budget (``WORKBOOK_CELLS_PER_BYTE`` per byte of file): a damaged file costs at most
    that and ends in an InputError, whatever the engine does with it (a Rust panic aborts the
    process it runs in; here that is the child)."""
    import multiprocessing

    path = Path(path)
    size = path.stat().st_size
    max_cells = int(max(WORKBOOK_CELLS_FLOOR, WORKBOOK_CELLS_PER_BYTE * size))
    memory = int(max(WORKBOOK_MEMORY_FLOOR, 2000 * size))
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    receiver, sender = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_workbook_child, args=(str(path), max_cells, memory, sender), daemon=True)
    child.start()
    sender.close()
    try:
        if not receiver.poll(timeout_s):
            raise InputError(f"the spreadsheet engine took more than {timeout_s:g} s on this {size}-byte "
                             "workbook (damaged file?)", path)
        try:
            status, payload = receiver.recv()
        except (EOFError, OSError):
            child.join(5.0)
            code = child.exitcode
            why = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
            raise InputError(f"the spreadsheet engine aborted on this workbook ({why}; it asked for more memory "
                             f"than a {size}-byte file justifies or hit a damaged record): damaged file?",
                             path) from None
    finally:
        receiver.close()
        if child.is_alive():
            child.join(1.0)
        if child.is_alive():
            child.kill()
            child.join()
    if status != "ok":
        raise InputError(f"Excel workbook cannot be read ({payload})", path)
    return payload
