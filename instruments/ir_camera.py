"""InfraTec IRBIS 3 ASCII exports (VarioTHERM / ImageIR infrared cameras): thermal frames.

Layout (confirmed structure, ``instrument_formats.md``): ``[Settings]`` with ``ImageWidth=``,
``ImageHeight=``, ``TempUnit=`` (°C, K or °F); ``[Parameter]`` with ``RecDate=22.03.2018`` and
``RecTime=14:05:31`` (maybe ``14:05:31.250`` or ``14:05:31,250``); optional blocks such as
``[FileInfo]`` and ``[MeasDefs]``; then ``[Data]`` with ImageHeight rows of ImageWidth values,
tab separated (``.asc``) or semicolon/comma separated (CSV; a trailing separator is allowed),
decimal comma or point. The header may be latin-1 (the degree sign), which is decoded with a note.

A sequence is one file per frame; give the folder (``reads_folders``) to read them as one
measurement, or one file to read just that frame. Frames are ordered by RecDate/RecTime; with
``--option frame_rate=HZ`` they are taken in file-name order (natural order, ``_2`` before
``_10``) at that rate instead, which is needed when RecTime is missing or repeats.

Result (kind ``thermal.frames``): ``arrays["frames"]``, a float array (time, y, x) in degC (row 0
is the top of the image); ``data``, a small table of ``time_s``, ``mean_C``, ``max_C``, ``min_C``
per frame; metadata ``width``, ``height``, ``pixel_pitch_m`` (option ``pixel_pitch_m``, else a
header key ``PixelPitch``/``PixelSize`` in mm unless it names its unit, else None), ``frame_times_s``,
``start`` (ISO date-time of the first frame), ``frame_files``, ``temp_unit`` and ``emissivity``.
"""

from __future__ import annotations

import math
import re
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd

from labfric import hookimpl
from labfric.errors import InputError
from labfric.measurement import Measurement
from labfric.reader import Reader, head_text, load_text, parse_float, parse_option_float
from labfric.units import to_si

_FRAME_EXTENSIONS = {".asc", ".csv", ".txt", ".dat", ".irb.txt"}
_PITCH_KEYS = ("pixelpitch", "pixel pitch", "pixelsize", "pixel size", "pixel_pitch", "geomresolution",
               "pixelabstand")
_MAX_SNIFF_FILES = 5


_SECTION = re.compile(r"^\s*\[[^\]]+\]\s*$")
_SETTINGS = re.compile(r"^\s*\[settings\]\s*$", re.IGNORECASE | re.MULTILINE)
_WIDTH_KEY = re.compile(r"^\s*imagewidth\s*=", re.IGNORECASE | re.MULTILINE)
_HEIGHT_KEY = re.compile(r"^\s*imageheight\s*=", re.IGNORECASE | re.MULTILINE)


def _is_irbis_text(text: str) -> bool:
    """An IRBIS export starts with a [Section] line, has [Settings] among its first lines, and the
    ImageWidth=/ImageHeight= keys on lines of their own."""
    lines = [ln for ln in text[:6000].splitlines() if ln.strip()]
    if not lines or not _SECTION.match(lines[0]):
        return False
    head = "\n".join(lines[:60])
    return bool(_SETTINGS.search("\n".join(lines[:10])) and _WIDTH_KEY.search(head) and _HEIGHT_KEY.search(head))


def _natural_key(path: Path) -> list:
    return [int(tok) if tok.isdigit() else tok.lower() for tok in re.split(r"(\d+)", path.name)]


def _number(text: str) -> float | None:
    t = text.strip()
    value = parse_float(t, "," if "," in t and "." not in t else ".")
    return None if value is None or math.isnan(value) else value


class _Frame:
    """One parsed IRBIS frame."""

    def __init__(self, path: Path, header: dict[str, str], values: np.ndarray, when: datetime | None,
                 notes: list[str]):
        self.path = path
        self.header = header
        self.values = values
        self.when = when
        self.notes = notes


class IrCameraReader(Reader):
    name = "ir_camera"
    version = "1.0"
    kinds = ("thermal.frames",)
    extensions = (".asc", ".csv", ".txt")
    description = ("InfraTec IRBIS 3 ASCII export (VarioTHERM/ImageIR): one frame per file, or a folder "
                   "of frames as one sequence; temperatures in degC")
    options = {
        "frame_rate": "frames per second (Hz): frame times from file-name order instead of RecTime",
        "pixel_pitch_m": "size of one pixel on the object in m (overrides the header)",
    }
    reads_folders = True

    # --- detection ----------------------------------------------------------------------------
    def sniff(self, path: Path) -> float:
        try:
            path = Path(path)
            if path.is_dir():
                candidates = sorted((p for p in path.iterdir() if p.is_file() and not p.name.startswith(".")),
                                    key=_natural_key)
                for p in candidates[:_MAX_SNIFF_FILES * 4]:
                    if _is_irbis_text(head_text(p)):
                        return 0.95
                return 0.0
            return 0.95 if _is_irbis_text(head_text(path)) else 0.0
        except Exception:  # sniffing never raises
            return 0.0

    # --- reading ------------------------------------------------------------------------------
    def read(self, path: Path, **options) -> list[Measurement]:
        path = Path(path)
        notes: list[str] = []
        frame_rate = parse_option_float(options, "frame_rate", path)
        if frame_rate is not None and not (frame_rate > 0 and math.isfinite(frame_rate)):
            raise InputError(f"option frame_rate={options['frame_rate']!r}: expected a positive number (Hz)", path)
        if path.is_dir():
            files = sorted((p for p in path.iterdir() if p.is_file() and not p.name.startswith(".")),
                           key=_natural_key)
            frame_files = []
            for p in files:
                if _is_irbis_text(head_text(p)):
                    frame_files.append(p)
                else:
                    notes.append(f"{p.name} skipped: not an IRBIS ASCII frame")
            if not frame_files:
                raise InputError("folder holds no IRBIS ASCII frames (files with [Settings] ImageWidth= "
                                 "ImageHeight= ... [Data])", path)
        else:
            frame_files = [path]
        frames = [self._read_frame(p) for p in frame_files]
        # one note per distinct problem, with the frames it concerns (not 500 copies of one note)
        concerns: dict[str, list[str]] = {}
        for fr in frames:
            for n in fr.notes:
                concerns.setdefault(n, []).append(fr.path.name)
        for n, names in concerns.items():
            if len(frames) == 1:
                notes.append(n)
            elif len(names) == len(frames):
                notes.append(f"all {len(frames)} frames: {n}")
            else:
                notes.append(f"{', '.join(names[:3])}{' ...' if len(names) > 3 else ''}: {n}")

        shape = frames[0].values.shape
        for fr in frames[1:]:
            if fr.values.shape != shape:
                raise InputError(f"frame is {fr.values.shape[1]}x{fr.values.shape[0]} pixels, the first frame "
                                 f"{shape[1]}x{shape[0]}: a sequence must have one image size", fr.path)

        if frame_rate is not None:
            times = np.arange(len(frames)) / frame_rate
            time_source = "frame_rate option (file-name order)"
        elif len(frames) == 1:
            times = np.zeros(1)
            time_source = "single frame"
        else:
            missing = [fr.path.name for fr in frames if fr.when is None]
            if missing:
                raise InputError(f"frame {missing[0]} has no RecDate/RecTime: pass --option frame_rate=HZ to time "
                                 "the frames from their file-name order", path)
            frames.sort(key=lambda fr: fr.when)
            seconds = np.array([(fr.when - frames[0].when).total_seconds() for fr in frames])
            repeats = np.flatnonzero(np.diff(seconds) <= 0)
            if repeats.size:
                a, b = frames[repeats[0]].path.name, frames[repeats[0] + 1].path.name
                raise InputError(f"frames {a} and {b} have the same RecTime (no milliseconds?): pass "
                                 "--option frame_rate=HZ to time the frames from their file-name order", path)
            times = seconds
            time_source = "RecDate/RecTime"

        stack = np.stack([fr.values for fr in frames]).astype(float)
        with np.errstate(invalid="ignore"):
            table = pd.DataFrame({
                "time_s": times.astype(float),
                "mean_C": np.nanmean(stack, axis=(1, 2)),
                "max_C": np.nanmax(stack, axis=(1, 2)),
                "min_C": np.nanmin(stack, axis=(1, 2)),
            })
        first = frames[0]
        pitch = parse_option_float(options, "pixel_pitch_m", path)
        if pitch is None:
            pitch = self._header_pitch(first.header, notes)
        emissivity = next((_number(v) for k, v in first.header.items() if k.lower().endswith("/emissivity")), None)
        metadata = {
            "instrument": "InfraTec IRBIS",
            "width": int(shape[1]),
            "height": int(shape[0]),
            "n_frames": len(frames),
            "pixel_pitch_m": pitch,
            "frame_times_s": [float(t) for t in times],
            "time_source": time_source,
            "start": first.when.isoformat() if first.when else None,
            "frame_files": [fr.path.name for fr in frames],
            "temp_unit": first.header.get("Settings/TempUnit"),
            "emissivity": emissivity,
            "original_units": {"frames": first.header.get("Settings/TempUnit") or "°C"},
        }
        units = {"time_s": "s", "mean_C": "degC", "max_C": "degC", "min_C": "degC"}
        return [Measurement(kind="thermal.frames", data=table, units=units, metadata=metadata,
                            header=dict(first.header), arrays={"frames": stack}, notes=notes)]

    # --- one frame ----------------------------------------------------------------------------
    def _read_frame(self, path: Path) -> _Frame:
        text, notes = load_text(path)
        lines = text.splitlines()
        header: dict[str, str] = {}
        section = ""
        data_at = None
        for i, raw in enumerate(lines):
            line = raw.strip()
            if not line:
                continue
            if line.startswith("[") and line.endswith("]"):
                section = line[1:-1].strip()
                if section.lower() == "data":
                    data_at = i + 1
                    break
                continue
            key, sep, value = line.partition("=")
            if sep:
                header[f"{section}/{key.strip()}" if section else key.strip()] = value.strip()
            else:
                header[f"{section}/{line}" if section else line] = ""
        if not _is_irbis_text(text):
            raise InputError("not an IRBIS ASCII export (expected [Settings] with ImageWidth= and ImageHeight=)", path)
        if data_at is None:
            raise InputError("no [Data] section (file cut off?)", path, len(lines))

        def integer(key: str) -> int:
            raw = next((v for k, v in header.items() if k.lower() == f"settings/{key.lower()}"), None)
            value = _number(raw) if raw is not None else None
            if value is None or value <= 0 or value != int(value):
                raise InputError(f"[Settings] {key}= must be a positive whole number, found {raw!r}", path)
            return int(value)

        width, height = integer("ImageWidth"), integer("ImageHeight")
        rows = [(i + 1, lines[i]) for i in range(data_at, len(lines)) if lines[i].strip()]
        if not rows:
            raise InputError(f"[Data] is empty, expected {height} rows of {width} values", path, data_at)
        sample = rows[0][1]
        if "\t" in sample:
            delimiter = "\t"
        elif ";" in sample:
            delimiter = ";"
        elif len(sample.split()) > 1 or "," not in sample:
            delimiter = None  # white space (then a comma can only be the decimal mark)
        else:
            delimiter = ","
        decimal = "." if delimiter == "," else ("," if re.search(r"\d,\d", sample) else ".")
        values = np.empty((height, width))
        bad: list[tuple[int, str]] = []
        for r, (lineno, line) in enumerate(rows):
            if r >= height:
                raise InputError(f"[Data] has more than ImageHeight={height} rows", path, lineno)
            fields = line.split(delimiter) if delimiter else line.split()
            fields = [f.strip() for f in fields]
            while fields and not fields[-1]:
                fields.pop()  # trailing separator
            if len(fields) != width:
                raise InputError(f"row {r + 1} of [Data] has {len(fields)} values, ImageWidth={width}", path, lineno)
            for c, token in enumerate(fields):
                v = parse_float(token, decimal)
                if v is None:
                    # a bad token spoils its pixel, never the frame (the validation counts it)
                    bad.append((lineno, token))
                    v = np.nan
                values[r, c] = v
        if bad and len(bad) * 2 > height * width:
            raise InputError(f"expected a temperature, found {bad[0][1]!r}", path, bad[0][0])
        if bad:
            notes.append(f"{len(bad)} pixel(s) that are no number left empty, first at line {bad[0][0]} "
                         f"({bad[0][1]!r})")
        if len(rows) < height:
            raise InputError(f"[Data] has {len(rows)} rows, ImageHeight={height} (file cut off?)", path,
                             rows[-1][0])

        unit = next((v for k, v in header.items() if k.lower() == "settings/tempunit"), "") or "°C"
        values = self._to_celsius(path, values, unit)
        return _Frame(path, header, values, self._when(path, header, notes), notes)

    @staticmethod
    def _to_celsius(path: Path, values: np.ndarray, unit: str) -> np.ndarray:
        u = unit.strip().replace("Â", "").replace("\ufffd", "°")
        low = u.lower().lstrip("°º").strip()
        if low in ("c", "degc", "celsius", "grad c"):
            return values
        if low in ("k", "kelvin"):
            return values - 273.15
        if low in ("f", "degf", "fahrenheit"):
            return (values - 32.0) * 5.0 / 9.0
        raise InputError(f"TempUnit={unit!r} is not a temperature unit (expected °C, K or °F; raw digital "
                         "levels need a calibrated export)", path)

    @staticmethod
    def _when(path: Path, header: dict[str, str], notes: list[str]) -> datetime | None:
        date = next((v for k, v in header.items() if k.lower().endswith("/recdate")), None)
        time = next((v for k, v in header.items() if k.lower().endswith("/rectime")), None)
        if not time:
            return None
        m = re.match(r"^\s*(\d{1,2}):(\d{2}):(\d{2})(?:[.,](\d{1,6}))?\s*$", time)
        if not m:
            notes.append(f"RecTime={time!r} not understood (expected hh:mm:ss[.ms])")
            return None
        hh, mm, ss = int(m.group(1)), int(m.group(2)), int(m.group(3))
        micro = int((m.group(4) or "0").ljust(6, "0"))
        day = datetime(1900, 1, 1)
        if date:
            d = date.strip()
            for fmt in ("%d.%m.%Y", "%Y-%m-%d", "%d/%m/%Y", "%m/%d/%Y", "%d.%m.%y"):
                try:
                    day = datetime.strptime(d, fmt)
                    break
                except ValueError:
                    continue
            else:
                notes.append(f"RecDate={date!r} not understood; frames timed within one day")
        try:
            return day.replace(hour=hh, minute=mm, second=ss, microsecond=micro)
        except ValueError:
            notes.append(f"RecTime={time!r} is not a time of day")
            return None

    @staticmethod
    def _header_pitch(header: dict[str, str], notes: list[str]) -> float | None:
        for key, value in header.items():
            name = key.split("/")[-1].strip().lower()
            if name not in _PITCH_KEYS:
                continue
            m = re.match(r"^\s*([-+]?\d+(?:[.,]\d+)?(?:[eE][-+]?\d+)?)\s*([^\s]*)\s*$", value)
            if not m:
                notes.append(f"{key}={value!r} is not a length")
                return None
            number = _number(m.group(1))
            si = to_si(number, m.group(2) or "mm", "m") if number is not None else None
            if si is None:
                notes.append(f"{key}={value!r} is not a length")
                return None
            return float(si)
        return None


@hookimpl
def register_readers():
    return [IrCameraReader()]
