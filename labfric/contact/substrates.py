"""Rigid substrate profiles z(x) for the hysteresis-friction solvers (heights and lengths in m).

A profile is periodic with period ``period_m``; ``height(x)`` and ``slope(x)`` (dz/dx) evaluate it
anywhere, ``sample(n)`` gives the heights and slopes on a uniform grid of one period (what the
spectral solver discretises), ``top_m`` is the height of the highest asperity tip (the reference
plane of the indentation: the thesis sets the zero level of indentation on top of the asperities,
section 4.4) and ``wavelengths_m`` the periods of the scales it is made of.

Specifications (the ``substrate`` parameter and ``[substrate] profile`` of a scene), SI units:

``sine:wavelength=2e-3,amplitude=1e-3[,tip_radius=210e-6][,phase=0]``
    z(x) = A cos(2 pi x / lambda) (a tip at x = 0, a cavity centre at x = lambda/2). ``amplitude``
    is half the peak-to-valley height. With ``tip_radius`` R the crest is blunted: see
    ``SineProfile``. ``height=`` (peak to valley, = 2 A) may be given instead of ``amplitude``.
``multi-indenter[:micro=1]``
    The thesis' multi-indenter (section 4.3.2, Fig. 121): lambda = 2 mm, height 2 mm, tip radius
    210 um, i.e. ``sine:wavelength=2e-3,amplitude=1e-3,tip_radius=210e-6``; with ``micro=1`` a
    micro wave of 20 um wavelength and 8 um height (``sine:wavelength=20e-6,amplitude=4e-6``) is
    added on top. Options ``wavelength``, ``height``, ``tip_radius``, ``micro_wavelength``,
    ``micro_height`` override the thesis' numbers.
``profile:PATH`` or a bare ``PATH``
    A measured line profile: a CSV/text file with columns ``x_m`` and ``z_m`` (or ``x``/``z``
    with a length unit in brackets, e.g. ``x [mm]``), or a ``surface.profile`` Measurement. It
    is made periodic: see ``MeasuredProfile``.
``A + B``
    Scales joined by ``+`` are summed into one profile whose period is the least common multiple
    of the parts' periods (``SumProfile``), e.g. ``multi-indenter+sine:wavelength=20e-6,amplitude=4e-6``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from labfric.errors import InputError

#: The thesis' multi-indenter (section 4.3.2): macro wave and micro wave, SI units.
MULTI_INDENTER = {"wavelength": 2e-3, "height": 2e-3, "tip_radius": 210e-6,
                  "micro_wavelength": 20e-6, "micro_height": 8e-6}


class Profile:
    """Base class: a periodic rigid profile. Subclasses define ``height``, ``slope``,
    ``period_m``, ``wavelengths_m`` and ``describe``."""

    period_m: float
    #: True when the profile is exactly periodic by construction (analytic scales); a measured
    #: profile is made periodic by the end-point correction and says so in ``notes``.
    exactly_periodic: bool = True
    notes: tuple[str, ...] = ()

    def height(self, x):
        raise NotImplementedError

    def slope(self, x):
        raise NotImplementedError

    @property
    def wavelengths_m(self) -> tuple[float, ...]:
        return (self.period_m,)

    @property
    def top_m(self) -> float:
        """Height of the highest tip (m), from a fine sampling refined by a parabola."""
        n = 1 << 16
        x = np.arange(n) * (self.period_m / n)
        z = self.height(x)
        i = int(np.argmax(z))
        zl, z0, zr = z[(i - 1) % n], z[i], z[(i + 1) % n]
        curvature = zl - 2.0 * z0 + zr
        if curvature < 0.0:
            return float(z0 - 0.125 * (zr - zl) ** 2 / curvature)
        return float(z0)

    @property
    def smallest_wavelength_m(self) -> float:
        return min(self.wavelengths_m)

    def sample(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Grid x_j = j P / n (j = 0..n-1) over one period P, heights and slopes there."""
        x = np.arange(n) * (self.period_m / n)
        return x, np.asarray(self.height(x), float), np.asarray(self.slope(x), float)

    def describe(self) -> str:
        raise NotImplementedError

    def __add__(self, other: "Profile") -> "Profile":
        return SumProfile((self, other))


@dataclass(frozen=True)
class SineProfile(Profile):
    """z(x) = A cos(k (x - x0)), k = 2 pi / lambda, optionally with a blunted crest.

    The crest of a sinusoid has the radius of curvature R_sine = 1 / (A k^2) = lambda^2/(4 pi^2 A)
    (101 um for lambda = 2 mm, A = 1 mm). A ``tip_radius`` R > R_sine replaces the crest by the
    circular arc of radius R that is tangent to the sinusoid (same height and slope, so the profile
    stays C1) at |x - x0| = x_t, the smallest root of
        x_t / sqrt(R^2 - x_t^2) = A k sin(k x_t);
    the arc's centre sits at z_c = A cos(k x_t) - sqrt(R^2 - x_t^2), its top at z_c + R (< A: the
    blunted crest is lower than the sinusoid's; for the multi-indenter x_t = 180.5 um and the top is
    54 um below A). Cavities (the sinusoid's troughs) are untouched. A sinusoid cannot be
    sharpened this way, so R < R_sine is an error.
    """

    wavelength: float
    amplitude: float
    tip_radius: float | None = None
    phase: float = 0.0  # x0, position of a tip, m

    def __post_init__(self):
        if not (self.wavelength > 0.0 and math.isfinite(self.wavelength)):
            raise InputError(f"sine profile: wavelength must be > 0 m, got {self.wavelength}")
        if not (self.amplitude >= 0.0 and math.isfinite(self.amplitude)):
            raise InputError(f"sine profile: amplitude must be >= 0 m, got {self.amplitude}")
        if self.tip_radius is not None:
            natural = self.natural_tip_radius
            if not self.tip_radius > 0.0:
                raise InputError(f"sine profile: tip_radius must be > 0 m, got {self.tip_radius}")
            if self.tip_radius < natural * (1.0 - 1e-9):
                raise InputError(
                    f"sine profile: tip_radius={self.tip_radius:g} m is smaller than the sinusoid's own "
                    f"crest radius lambda^2/(4 pi^2 A) = {natural:g} m; a crest can be blunted, not sharpened")

    @property
    def k(self) -> float:
        return 2.0 * math.pi / self.wavelength

    @property
    def period_m(self) -> float:
        return self.wavelength

    @property
    def natural_tip_radius(self) -> float:
        return math.inf if self.amplitude == 0.0 else 1.0 / (self.amplitude * self.k ** 2)

    @cached_property
    def _arc(self) -> tuple[float, float] | None:
        """(x_t, z_c) of the blunted crest, None for a plain sinusoid."""
        R = self.tip_radius
        if R is None or self.amplitude == 0.0 or R <= self.natural_tip_radius * (1.0 + 1e-12):
            return None
        return _tangent_arc(self.amplitude, self.k, R, self.wavelength)

    def _local(self, x):
        # position relative to the nearest tip, in [-lambda/2, lambda/2)
        x = np.asarray(x, dtype=float) - self.phase
        return x - self.wavelength * np.floor(x / self.wavelength + 0.5)

    def height(self, x):
        s = self._local(x)
        z = self.amplitude * np.cos(self.k * s)
        arc = self._arc
        if arc is not None:
            xt, zc = arc
            R = float(self.tip_radius)
            on = np.abs(s) < xt
            z = np.where(on, zc + np.sqrt(np.maximum(R * R - s * s, 0.0)), z)
        return z

    def slope(self, x):
        s = self._local(x)
        dz = -self.amplitude * self.k * np.sin(self.k * s)
        arc = self._arc
        if arc is not None:
            xt, _ = arc
            R = float(self.tip_radius)
            on = np.abs(s) < xt
            dz = np.where(on, -s / np.sqrt(np.maximum(R * R - s * s, 1e-300)), dz)
        return dz

    @property
    def top_m(self) -> float:
        arc = self._arc
        return self.amplitude if arc is None else arc[1] + float(self.tip_radius)

    @property
    def tangent_point_m(self) -> float | None:
        arc = self._arc
        return None if arc is None else arc[0]

    def describe(self) -> str:
        out = f"sine:wavelength={self.wavelength:g},amplitude={self.amplitude:g}"
        if self.tip_radius is not None:
            out += f",tip_radius={self.tip_radius:g}"
        if self.phase:
            out += f",phase={self.phase:g}"
        return out


def _tangent_arc(A: float, k: float, R: float, wavelength: float) -> tuple[float, float]:
    from scipy.optimize import brentq

    def f(x):
        return x / np.sqrt(R * R - x * x) - A * k * np.sin(k * x)

    upper = min(R, 0.5 * wavelength) * (1.0 - 1e-12)
    grid = np.linspace(upper * 1e-6, upper, 2001)
    values = f(grid)
    change = np.nonzero((values[:-1] < 0.0) & (values[1:] >= 0.0))[0]
    if change.size == 0:  # cannot happen for R > 1/(A k^2); kept as a guard with a clear message
        raise InputError(f"sine profile: no circular crest of radius {R:g} m is tangent to the sinusoid")
    i = int(change[0])
    xt = float(brentq(f, grid[i], grid[i + 1], xtol=1e-15 * wavelength, rtol=1e-14))
    zc = A * math.cos(k * xt) - math.sqrt(R * R - xt * xt)
    return xt, zc


@dataclass(frozen=True)
class SumProfile(Profile):
    """The sum of scales (e.g. macro + micro wave). Its period is the least common multiple of the
    parts' periods; incommensurate periods (no common multiple within 100 times the largest
    period) are an InputError."""

    parts: tuple[Profile, ...]

    def __post_init__(self):
        flat: list[Profile] = []
        for p in self.parts:
            flat.extend(p.parts if isinstance(p, SumProfile) else (p,))
        object.__setattr__(self, "parts", tuple(flat))
        self.period_m  # validates commensurability

    @property
    def period_m(self) -> float:
        return common_period([p.period_m for p in self.parts])

    @property
    def wavelengths_m(self) -> tuple[float, ...]:
        return tuple(w for p in self.parts for w in p.wavelengths_m)

    @property
    def exactly_periodic(self) -> bool:  # type: ignore[override]
        return all(p.exactly_periodic for p in self.parts)

    @property
    def notes(self) -> tuple[str, ...]:  # type: ignore[override]
        return tuple(n for p in self.parts for n in p.notes)

    def height(self, x):
        return sum(p.height(x) for p in self.parts)

    def slope(self, x):
        return sum(p.slope(x) for p in self.parts)

    def describe(self) -> str:
        return "+".join(p.describe() for p in self.parts)


def common_period(periods: list[float], max_ratio: int = 100, tol: float = 1e-6) -> float:
    """Least common multiple of real periods: the smallest multiple m*P_max (m <= max_ratio) of the
    largest period that holds a whole number of every period, to within ``tol`` of a period."""
    periods = [float(p) for p in periods]
    largest = max(periods)
    for m in range(1, max_ratio + 1):
        L = m * largest
        if all(abs(L / p - round(L / p)) <= tol for p in periods):
            return L
    raise InputError("substrate scales have incommensurate wavelengths "
                     f"({', '.join(f'{p:g}' for p in periods)} m): no common period within {max_ratio} "
                     "times the largest; compute the scales separately (scales=separate)")


class MeasuredProfile(Profile):
    """A measured line profile made periodic.

    The samples (x sorted, duplicates averaged) are detrended by the straight line through the
    first and last point, so the profile closes on itself: z(x_0) = z(x_end), period
    P = x_end - x_0; the mean height is removed. A measured profile is one period of a periodic
    substrate only by this construction: the result says so.

    Between the samples (``interpolation``):

    ``"fourier"`` (the default for uniformly sampled profiles) - the band-limited trigonometric
        interpolant of the M samples of the period (Whittaker-Shannon: the one profile with no
        roughness beyond the sampling's Nyquist wavenumber pi/dx that passes through every
        sample). The instrument did not resolve anything finer, so this adds no roughness of its
        own; ``sample(n)`` is exact (zero-padding of the samples' FFT, n >= M; for n < M the
        profile low-passed to the grid), its slope the exact spectral derivative. Why it matters:
        the piecewise-linear interpolant has a kink at every sample, i.e. spurious roughness with
        a q^-4 spectrum beyond pi/dx that the contact resolves ever more of as the solver grid is
        refined: on the 4096-point sample granite (102 mm, dx = 25 um, H-CB40 at 0.26 MPa,
        0.1 m/s) mu went 0.062 / 0.082 / 0.097 / 0.108 at 4096 / 8192 / 16384 / 32768 grid points
        with linear interpolation (no convergence in sight), 0.084 / 0.1122 / 0.1164 / 0.1173
        band-limited (second order).
    ``"linear"`` - the periodic piecewise-linear interpolant (what a CAD import of the points as
        segments gives, e.g. the thesis' ABAQUS rigid surface); also used when the samples are
        not uniformly spaced (the band-limited reading needs a uniform grid).
    """

    exactly_periodic = False
    #: oversampling of the band-limited interpolant behind ``height``/``slope`` at arbitrary x
    #: (linear interpolation between points dx/16 apart: error below 1e-3 of the profile's
    #: curvature term, far below any solver's discretisation)
    OVERSAMPLING = 16

    def __init__(self, x, z, source: str = "measured profile", interpolation: str = "auto"):
        x = np.asarray(x, dtype=float).ravel()
        z = np.asarray(z, dtype=float).ravel()
        ok = np.isfinite(x) & np.isfinite(z)
        cleaning = []
        if not ok.all():
            first = int(np.flatnonzero(~ok)[0])
            cleaning.append(f"{source}: {int((~ok).sum())} of {ok.size} points with a non-finite x or height dropped "
                            f"(the first is sample {first + 1}); the profile is interpolated across them")
        x, z = x[ok], z[ok]
        if x.size < 8:
            raise InputError(f"{source}: a measured profile needs at least 8 finite (x, z) points, got {x.size}")
        order = np.argsort(x, kind="stable")
        x, z = x[order], z[order]
        xu, inverse = np.unique(x, return_inverse=True)
        if xu.size < x.size:
            counts = np.bincount(inverse)
            spread = np.bincount(inverse, weights=z * z) / counts - (np.bincount(inverse, weights=z) / counts) ** 2
            cleaning.append(f"{source}: {x.size - xu.size} duplicate x values (the first at x = {xu[np.argmax(counts > 1)]:g} m)"
                            f"; their heights averaged (largest spread {math.sqrt(max(spread.max(), 0.0)):.3g} m)")
            z = np.bincount(inverse, weights=z) / counts
            x = xu
        span = x[-1] - x[0]
        if not span > 0.0:
            raise InputError(f"{source}: the profile's x values span no length")
        z = z - (z[0] + (z[-1] - z[0]) * (x - x[0]) / span)
        self._x = x - x[0]
        self._z = z - np.trapezoid(z, self._x) / span
        self.period_m = float(span)
        self.source = source
        self.n_points = int(x.size)
        steps = np.diff(self._x)
        self.sampling_m = float(np.median(steps))
        uniform = bool(np.abs(steps - span / steps.size).max() <= 1e-6 * span / steps.size)
        if interpolation not in ("auto", "fourier", "linear"):
            raise InputError(f"{source}: interpolation must be 'fourier' or 'linear', got {interpolation!r}")
        if interpolation == "fourier" and not uniform:
            raise InputError(f"{source}: the band-limited (fourier) interpolation needs uniformly spaced x; "
                             "use interpolation=linear")
        self.interpolation = "fourier" if (interpolation in ("auto", "fourier") and uniform) else "linear"
        notes = cleaning + [f"{source}: treated as one period ({span:g} m) of a periodic substrate "
                            "(straight line through the end points removed)"]
        if self.interpolation == "fourier":
            # the M = n_points - 1 samples of one period (the last one closes it, equal to the first)
            self._spectrum = np.fft.rfft(self._z[:-1])
            notes.append(f"{source}: band-limited (Fourier) interpolation between the samples")
        else:
            self._spectrum = None
            notes.append(f"{source}: piecewise-linear interpolation between the samples"
                         + ("" if uniform else " (the samples are not uniformly spaced)"))
        self.notes = tuple(notes)

    # -- band-limited interpolant ----------------------------------------------------------------
    def _fourier_grid(self, n: int, derivative: bool = False) -> np.ndarray:
        """Heights (or slopes) of the band-limited interpolant on n uniform points of the period."""
        m = self.n_points - 1
        c = np.zeros(n // 2 + 1, dtype=complex)
        keep = min(self._spectrum.size, c.size)
        c[:keep] = self._spectrum[:keep]
        if m % 2 == 0 and keep == self._spectrum.size and n > m:
            c[keep - 1] *= 0.5  # the samples' Nyquist term is shared by +q and -q on a finer grid
        if n < m and n % 2 == 0:
            c[-1] = c[-1].real  # the grid's own Nyquist term of a real signal
        if derivative:
            c = c * (2j * math.pi / self.period_m) * np.arange(c.size)
            if n % 2 == 0:
                c[-1] = 0.0  # the derivative of the grid's Nyquist cosine vanishes on the grid
        return np.fft.irfft(c, n=n) * (n / m)

    @cached_property
    def _fine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = self.OVERSAMPLING * (self.n_points - 1)
        xs = np.arange(n + 1) * (self.period_m / n)
        zs = self._fourier_grid(n)
        ss = self._fourier_grid(n, derivative=True)
        return xs, np.append(zs, zs[0]), np.append(ss, ss[0])

    def height(self, x):
        s = np.mod(np.asarray(x, dtype=float), self.period_m)
        if self.interpolation == "fourier":
            xs, zs, _ = self._fine
            return np.interp(s, xs, zs)
        return np.interp(s, self._x, self._z)

    def slope(self, x):
        s = np.mod(np.asarray(x, dtype=float), self.period_m)
        if self.interpolation == "fourier":
            xs, _, ss = self._fine
            return np.interp(s, xs, ss)
        # the slope of the periodic linear interpolant (piecewise constant)
        i = np.clip(np.searchsorted(self._x, s, side="right") - 1, 0, self._x.size - 2)
        return (self._z[i + 1] - self._z[i]) / (self._x[i + 1] - self._x[i])

    def sample(self, n: int):
        n = int(n)
        x = np.arange(n) * (self.period_m / n)
        if self.interpolation == "fourier":
            return x, self._fourier_grid(n), self._fourier_grid(n, derivative=True)
        z = self.height(x)
        h = self.period_m / n
        slope = (np.roll(z, -1) - np.roll(z, 1)) / (2.0 * h)
        return x, z, slope

    @property
    def top_m(self) -> float:
        if self.interpolation == "fourier":
            # the highest point of the fine grid, refined by the parabola through it and its neighbours
            zs = self._fine[1][:-1]
            i = int(np.argmax(zs))
            left, mid, right = zs[i - 1], zs[i], zs[(i + 1) % zs.size]
            curvature = left - 2.0 * mid + right
            if curvature < 0.0:
                return float(mid - 0.125 * (right - left) ** 2 / curvature)
            return float(mid)
        return float(self._z.max())

    @property
    def wavelengths_m(self) -> tuple[float, ...]:
        # the finest scale that the samples resolve: two sampling steps
        return (self.period_m, 2.0 * self.sampling_m)

    def describe(self) -> str:
        return f"profile:{self.source}"

    def reinterpolated(self, interpolation: str) -> "MeasuredProfile":
        """The same samples with another ``interpolation`` (detrending is idempotent)."""
        if interpolation in ("auto", self.interpolation):
            return self
        return MeasuredProfile(self._x, self._z, source=self.source, interpolation=interpolation)


# ---------------------------------------------------------------------------------------------
# parsing the specification strings
# ---------------------------------------------------------------------------------------------

_SPLIT_PLUS = re.compile(r"(?<![0-9.][eE])\+")


def parse_substrate(spec: str, base_dir: str | Path | None = None) -> Profile:
    """A Profile from a specification string (see the module docstring). ``base_dir`` resolves
    relative file paths (a scene's folder)."""
    profiles = parse_substrate_terms(spec, base_dir)
    return profiles[0] if len(profiles) == 1 else SumProfile(tuple(profiles))


def parse_substrate_terms(spec: str, base_dir: str | Path | None = None) -> list[Profile]:
    """The scales of a specification, one Profile per '+'-joined term (a preset such as
    ``multi-indenter:micro=1`` gives its own scales), not yet summed."""
    if not isinstance(spec, str) or not spec.strip():
        raise InputError("substrate: expected a profile such as 'sine:wavelength=2e-3,amplitude=1e-3', "
                         "'multi-indenter' or a profile file")
    spec = spec.strip()
    path = _as_path(spec, base_dir)
    if path is not None:
        return [read_profile_file(path)]
    terms = [t.strip() for t in _SPLIT_PLUS.split(spec)]
    if any(not t for t in terms):
        raise InputError(f"substrate {spec!r}: an empty term around '+'")
    out: list[Profile] = []
    for t in terms:
        p = _parse_term(t, base_dir)
        out.extend(p.parts if isinstance(p, SumProfile) else (p,))
    return out


def _as_path(spec: str, base_dir) -> Path | None:
    candidate = spec[len("profile:"):] if spec.startswith("profile:") else spec
    p = Path(candidate).expanduser()
    if not p.is_absolute() and base_dir is not None:
        q = Path(base_dir) / p
        if q.is_file():
            return q
    if p.is_file():
        return p
    if spec.startswith("profile:"):
        raise InputError("substrate profile file not found", candidate)
    return None


def _parse_options(text: str, term: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        if "=" not in item:
            raise InputError(f"substrate term {term!r}: expected key=value, got {item!r}")
        key, value = (s.strip() for s in item.split("=", 1))
        out[key.lower()] = value
    return out


def _number(options: dict[str, str], key: str, term: str, default=None) -> float | None:
    if key not in options:
        return default
    try:
        return float(options[key])
    except ValueError:
        raise InputError(f"substrate term {term!r}: {key}={options[key]!r} is not a number (SI units, m)") from None


def _parse_term(term: str, base_dir) -> Profile:
    path = _as_path(term, base_dir)
    if path is not None:
        return read_profile_file(path)
    name, _, rest = term.partition(":")
    name = name.strip().lower().replace("_", "-")
    options = _parse_options(rest, term)
    if name == "sine":
        known = {"wavelength", "amplitude", "height", "tip_radius", "phase"}
        _reject_unknown(options, known, term)
        wavelength = _number(options, "wavelength", term)
        amplitude = _number(options, "amplitude", term)
        height = _number(options, "height", term)
        if wavelength is None or (amplitude is None and height is None):
            raise InputError(f"substrate term {term!r}: a sine needs wavelength= and amplitude= (m)")
        if amplitude is None:
            amplitude = 0.5 * float(height)
        return SineProfile(wavelength, amplitude, _number(options, "tip_radius", term),
                           _number(options, "phase", term, 0.0))
    if name in ("multi-indenter", "multiindenter"):
        known = set(MULTI_INDENTER) | {"micro"}
        _reject_unknown(options, known, term)
        g = {k: _number(options, k, term, v) for k, v in MULTI_INDENTER.items()}
        macro = SineProfile(g["wavelength"], 0.5 * g["height"], g["tip_radius"])
        if options.get("micro", "0").strip().lower() in ("1", "true", "yes", "on"):
            micro = SineProfile(g["micro_wavelength"], 0.5 * g["micro_height"])
            return SumProfile((macro, micro))
        return macro
    raise InputError(f"substrate term {term!r}: unknown profile (expected sine:..., multi-indenter[:micro=1] "
                     "or an existing profile file)")


def _reject_unknown(options: dict[str, str], known: set[str], term: str) -> None:
    unknown = sorted(set(options) - known)
    if unknown:
        raise InputError(f"substrate term {term!r}: unknown option(s) {', '.join(unknown)} "
                         f"(options: {', '.join(sorted(known))})")


def read_profile_file(path: str | Path) -> MeasuredProfile:
    """A measured profile from a delimited text file with x and z columns (metres unless the
    header gives a unit, e.g. 'x [mm]'); InputError naming the file otherwise."""
    import pandas as pd

    from labfric.reader import split_name_unit
    from labfric.units import factor_to_si

    path = Path(path)
    try:
        table = pd.read_csv(path, sep=None, engine="python", comment="#")
    except Exception as exc:
        instrument = _read_with_a_reader(path)
        if instrument is not None:
            return instrument
        raise InputError(f"cannot be read as a profile table ({type(exc).__name__}: {exc})", path) from None
    columns: dict[str, tuple[str, float]] = {}
    for col in table.columns:
        name, unit = split_name_unit(str(col))
        key = name.strip().lower()
        if key in ("x_m", "z_m"):
            columns[key[0]] = (col, 1.0)
        elif key in ("x", "z", "height", "position"):
            factor = factor_to_si(unit or "m", expect="m")
            if factor is None:
                raise InputError(f"column {col!r} has unit {unit!r}, expected a length unit", path, column=str(col))
            columns.setdefault("z" if key in ("z", "height") else "x", (col, factor))
    if "x" not in columns or "z" not in columns:
        instrument = _read_with_a_reader(path)
        if instrument is not None:
            return instrument
        raise InputError("expected profile columns x_m and z_m (or 'x [unit]' and 'z [unit]'), "
                         "or a profilometer export a reader recognises", path)
    try:
        x = table[columns["x"][0]].astype(float).to_numpy() * columns["x"][1]
        z = table[columns["z"][0]].astype(float).to_numpy() * columns["z"][1]
    except (TypeError, ValueError):
        raise InputError("profile columns x and z must be numeric", path) from None
    return MeasuredProfile(x, z, source=str(path))


def _read_with_a_reader(path: Path) -> MeasuredProfile | None:
    """A profilometer export (Gwyddion, Dektak, .frt, ...) given as ``substrate=PATH``: read by
    the reader that recognises it (the registry's detection), or None when none does."""
    from labfric.registry import build_registry

    registry = build_registry()
    try:
        measurements = registry.read(path)
    except InputError:
        return None
    profiles = [m for m in measurements if m.kind == "surface.profile"]
    if len(profiles) != 1:
        return None
    return profile_from_measurement(profiles[0])


def profile_from_measurement(measurement) -> MeasuredProfile:
    """A MeasuredProfile from a ``surface.profile`` Measurement (canonical columns x_m, z_m)."""
    data = measurement.data
    source = measurement.label if getattr(measurement, "provenance", None) else "surface.profile measurement"
    return MeasuredProfile(data["x_m"].to_numpy(float), data["z_m"].to_numpy(float), source=source)
