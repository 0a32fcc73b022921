"""Tribometer sample runs: one simulated linear-friction test written in three dialects.

The run follows the thesis (sections 3.5 and 4.1, Figure 80): a rubber block (H-CB40) on a
substrate at 0.26 MPa nominal pressure, dead-weight normal load, speed steps 0.1, 1, 10 and
100 mm/s, each run once forward and once backward over the same stroke, with a stick phase at
the start of every stroke, an acceleration ramp, a constant-speed plateau, a deceleration ramp
and a rest during which the force relaxes back.

Truth (what tests compare with):
* normal force ``NORMAL_FORCE_N`` = 60 N = 0.26 MPa x ``BLOCK_AREA_M2`` (a 15.2 mm x 15.2 mm block);
* friction coefficient while sliding at the set speed v (m/s), a log-parabola peaking at 1.2 at
  10 mm/s: ``mu(v) = 1.2 - 0.15 * log10(v / 0.01)**2`` (0.6, 1.05, 1.2, 1.05 at the four speeds),
  :func:`mu_truth`; the friction force has the sign of the velocity (positive forward);
* stick phase: from its value at rest the force changes with the drive travel at
  ``STICK_STIFFNESS_N_M`` until it reaches the static force ``(1 + STATIC_OVERSHOOT) mu F_N``,
  then it decays to ``mu F_N`` over ``SLIP_DECAY_LENGTH_M`` (exponential in sliding distance);
  after the stop it relaxes to zero with time constant ``RELAXATION_TIME_S``;
* the drive accelerates at ``ACCELERATION_M_S2`` (ramp at least ``MIN_RAMP_TIME_S``) over a stroke
  of ``STROKE_LENGTH_M``; plateau = the constant-speed part;
* the friction transducer reads ``FRICTION_OFFSET_N`` at rest (zero offset);
* noise, independent normal per sample: friction force 1 % of the force (vibrations) plus
  ``FRICTION_SENSOR_NOISE_N``; a 0.5 % ripple at the substrate wavelength ``RIPPLE_WAVELENGTH_M``
  (2 mm, the multi-indenter); normal force ``NORMAL_FORCE_NOISE_N``; position
  ``POSITION_NOISE_M``; the velocity channel (English file only) 0.2 % plus 1 um/s;
  temperature 20 degC with 0.02 K noise;
* sampling: 5 Hz for 0.1 and 1 mm/s, 500 Hz for 10 and 100 mm/s (the program switches the rate,
  which starts a new LabVIEW segment); the 10 s pause between the two rates is not recorded, and
  rests at 500 Hz are shortened to ``FAST_REST_S`` to keep the files small.

Files (each < 400 KB), all from the same noisy run (:func:`simulate_run` with the generator's
random stream), so their values agree to the printed digits:
* ``tribometer_de_untitled.lvm``: German locale (cp1252, decimal comma), channels ``Untitled``
  (temperature, degC), ``Untitled 1`` (position, mm), ``Untitled 2`` (normal force, N),
  ``Untitled 3`` (friction force, N) + a ``Comment`` column on the first row of each stroke; two
  segments (5 Hz and 500 Hz), time continuous; the second segment's ``Samples`` is wrong
  (``DE_WRONG_SAMPLES``). Its channel map (``CHANNEL_MAP_DE``) is in
  ``tribometer_de_untitled.channels.toml`` beside it, as a lab keeps one for its rig; without that
  file it needs ``--option channels=...``.
* ``tribometer_en_named.lvm``: English (decimal point), named channels ``Position``, ``Velocity``,
  ``Normal Force``, ``Friction Force`` in mm, mm/s, N, N; one segment per speed step, whose
  ``X_Value`` restarts at 0 (segment start time in the segment header's ``Time``).
* ``tribometer_de_program.csv``: a custom program's CSV: UTF-8 with BOM, ``;`` and decimal comma,
  a few ``key;value`` lines, then ``Zeit;Weg;Normalkraft;Reibkraft;Temperatur`` and a units row
  ``s;mm;N;N;°C`` (no speed channel).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

COMPOUND = "H-CB40"
NOMINAL_PRESSURE_PA = 0.26e6
NORMAL_FORCE_N = 60.0
BLOCK_AREA_M2 = NORMAL_FORCE_N / NOMINAL_PRESSURE_PA  # 2.31e-4 m2

MU_PEAK = 1.2
MU_PEAK_SPEED_M_S = 0.01
MU_CURVATURE = 0.15  # per decade squared

SPEEDS_M_S = (1e-4, 1e-3, 1e-2, 1e-1)
SAMPLE_RATE_HZ = {1e-4: 5.0, 1e-3: 5.0, 1e-2: 500.0, 1e-1: 500.0}
STROKE_LENGTH_M = 0.02
ACCELERATION_M_S2 = 3.0
MIN_RAMP_TIME_S = 0.02
SLOW_REST_S = 4.0
FAST_REST_S = 0.4
UNRECORDED_PAUSE_S = 10.0

STICK_STIFFNESS_N_M = 1.5e5
STATIC_OVERSHOOT = 0.15
SLIP_DECAY_LENGTH_M = 0.3e-3
RELAXATION_TIME_S = 1.0

FRICTION_OFFSET_N = 0.8
FRICTION_NOISE_REL = 0.01
FRICTION_SENSOR_NOISE_N = 0.05
RIPPLE_REL = 0.005
RIPPLE_WAVELENGTH_M = 2e-3
NORMAL_FORCE_NOISE_N = 0.15
POSITION_NOISE_M = 0.5e-6
VELOCITY_NOISE_REL = 0.002
VELOCITY_NOISE_M_S = 1e-6
TEMPERATURE_C = 20.0
TEMPERATURE_NOISE_K = 0.02

DE_WRONG_SAMPLES = 1000
CHANNEL_MAP_DE = "time:X_Value,position:Untitled 1,normal_force:Untitled 2,friction_force:Untitled 3"
START_CLOCK_S = 10 * 3600 + 15 * 60 + 2.512  # 10:15:02.512 on 2019/03/12
DATE = "2019/03/12"


def mu_truth(speed_m_s):
    """The friction coefficient of the truth at sliding speed ``speed_m_s`` (m/s, sign ignored)."""
    v = np.abs(np.asarray(speed_m_s, dtype=float))
    return MU_PEAK - MU_CURVATURE * np.log10(v / MU_PEAK_SPEED_M_S) ** 2


def _drive(v_set: float, rate: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Drive travel (m, from 0 to the stroke length) and speed (m/s) of one stroke, sampled at
    ``rate`` from the start of motion; and the stroke's duration (s)."""
    ramp = max(v_set / ACCELERATION_M_S2, MIN_RAMP_TIME_S)
    acc = v_set / ramp
    cruise = (STROKE_LENGTH_M - v_set * ramp) / v_set
    duration = 2 * ramp + cruise
    t = np.arange(0.0, duration, 1.0 / rate)
    s = np.where(t < ramp, 0.5 * acc * t**2,
                 np.where(t < ramp + cruise, 0.5 * acc * ramp**2 + v_set * (t - ramp),
                          STROKE_LENGTH_M - 0.5 * acc * np.clip(duration - t, 0, None) ** 2))
    v = np.where(t < ramp, acc * t, np.where(t < ramp + cruise, v_set, acc * (duration - t)))
    return s, v, duration


def simulate_run(rng: np.random.Generator | None = None) -> dict[str, np.ndarray]:
    """The whole run, in SI units, one entry per recorded sample.

    Keys: ``time_s``, ``position_m``, ``velocity_m_s`` (the drive), ``normal_force_N``,
    ``friction_force_N`` (what the transducers read, with offset and noise), ``temperature_C``,
    the noise-free ``true_position_m``, ``true_friction_force_N`` (without offset), and labels
    ``segment`` (0 for 5 Hz, 1 for 500 Hz), ``speed_step`` (index into SPEEDS_M_S, -1 at rest
    before the first stroke), ``stroke`` (0, 1, ... for moving samples, -1 at rest),
    ``set_speed_m_s`` and ``plateau`` (True on the constant-speed part of a stroke).
    With ``rng=None`` the measured channels are noise-free.
    """
    parts: dict[str, list[np.ndarray]] = {k: [] for k in (
        "time_s", "true_position_m", "velocity_m_s", "true_friction_force_N", "segment",
        "speed_step", "stroke", "set_speed_m_s", "plateau")}

    def add(t, x, v, f, segment, step, stroke, v_set, plateau):
        n = len(t)
        parts["time_s"].append(t)
        parts["true_position_m"].append(x)
        parts["velocity_m_s"].append(v)
        parts["true_friction_force_N"].append(f)
        parts["segment"].append(np.full(n, segment))
        parts["speed_step"].append(np.full(n, step))
        parts["stroke"].append(np.full(n, stroke) if np.isscalar(stroke) else stroke)
        parts["set_speed_m_s"].append(np.full(n, v_set))
        parts["plateau"].append(plateau)

    t_now, x_now, force_now, stroke_no = 0.0, 0.0, 0.0, 0
    t_stop = 0.0  # time the last motion ended (the force relaxes from then on)
    force_at_stop = 0.0
    previous_rate = None
    for step, v_set in enumerate(SPEEDS_M_S):
        rate = SAMPLE_RATE_HZ[v_set]
        segment = 0 if rate < 100 else 1
        rest = SLOW_REST_S if rate < 100 else FAST_REST_S
        if previous_rate is not None and rate != previous_rate:
            t_now += UNRECORDED_PAUSE_S
        previous_rate = rate
        for direction in (+1, -1):
            # rest: the drive stands still, the force relaxes from its value at the stop
            t = t_now + np.arange(0.0, rest, 1.0 / rate)
            f = force_at_stop * np.exp(-(t - t_stop) / RELAXATION_TIME_S)
            add(t, np.full(len(t), x_now), np.zeros(len(t)), f, segment, step if t_now > 0 else -1,
                -1, 0.0, np.zeros(len(t), bool))
            t_now = t[-1] + 1.0 / rate
            force_now = force_at_stop * np.exp(-(t_now - t_stop) / RELAXATION_TIME_S)
            # stroke: stick (force follows the drive elastically), then slip to the kinetic value
            s, v, duration = _drive(v_set, rate)
            mu = float(mu_truth(v_set))
            f_static = (1.0 + STATIC_OVERSHOOT) * mu * NORMAL_FORCE_N
            s_slip = max(f_static - direction * force_now, 0.0) / STICK_STIFFNESS_N_M
            stick = force_now + direction * STICK_STIFFNESS_N_M * s
            slip = direction * mu * NORMAL_FORCE_N * (
                1.0 + STATIC_OVERSHOOT * np.exp(-np.clip(s - s_slip, 0, None) / SLIP_DECAY_LENGTH_M))
            f = np.where(s < s_slip, stick, slip)
            plateau = np.isclose(v, v_set, rtol=1e-9, atol=0.0)
            add(t_now + np.arange(len(s)) / rate, x_now + direction * s, direction * v, f,
                segment, step, stroke_no, direction * v_set, plateau)
            stroke_no += 1
            t_stop = t_now + duration
            force_at_stop = f[-1]
            t_now = t_now + len(s) / rate
            x_now = x_now + direction * STROKE_LENGTH_M
    # final rest of the run
    rate = previous_rate
    t = t_now + np.arange(0.0, FAST_REST_S if rate >= 100 else SLOW_REST_S, 1.0 / rate)
    add(t, np.full(len(t), x_now), np.zeros(len(t)),
        force_at_stop * np.exp(-(t - t_stop) / RELAXATION_TIME_S), 1 if rate >= 100 else 0,
        len(SPEEDS_M_S) - 1, -1, 0.0, np.zeros(len(t), bool))

    run = {k: np.concatenate(v) for k, v in parts.items()}
    n = len(run["time_s"])
    true_f = run["true_friction_force_N"]
    travel = np.abs(run["true_position_m"])
    ripple = RIPPLE_REL * np.abs(true_f) * np.sin(2 * np.pi * travel / RIPPLE_WAVELENGTH_M)
    if rng is None:
        zeros = np.zeros(n)
        noise_f = noise_fs = noise_n = noise_x = noise_v = noise_T = zeros
    else:
        noise_f, noise_fs, noise_n, noise_x, noise_v, noise_T = rng.standard_normal((6, n))
    run["friction_force_N"] = (true_f * (1 + FRICTION_NOISE_REL * noise_f) + ripple
                               + FRICTION_OFFSET_N + FRICTION_SENSOR_NOISE_N * noise_fs)
    run["normal_force_N"] = NORMAL_FORCE_N + NORMAL_FORCE_NOISE_N * noise_n
    run["position_m"] = run["true_position_m"] + POSITION_NOISE_M * noise_x
    v = run["velocity_m_s"]
    run["measured_velocity_m_s"] = v + (VELOCITY_NOISE_REL * np.abs(v) + VELOCITY_NOISE_M_S) * noise_v
    run["temperature_C"] = TEMPERATURE_C + TEMPERATURE_NOISE_K * noise_T
    return run


# --- writing -------------------------------------------------------------------------------------

def _fmt(values: np.ndarray, decimals: int, comma: bool) -> list[str]:
    out = [f"{v:.{decimals}f}" for v in values]
    return [s.replace(".", ",") for s in out] if comma else out


def _clock(seconds: float, comma: bool) -> str:
    h, rem = divmod(seconds, 3600.0)
    m, s = divmod(rem, 60.0)
    text = f"{int(h):02d}:{int(m):02d}:{s:013.10f}"
    return text.replace(".", ",") if comma else text


def _lvm_file_header(comma: bool, operator: str, project: str, description: str) -> list[str]:
    return ["LabVIEW Measurement\t", "Writer_Version\t2", "Reader_Version\t2", "Separator\tTab",
            f"Decimal_Separator\t{',' if comma else '.'}", "Multi_Headings\tYes", "X_Columns\tOne",
            "Time_Pref\tRelative", f"Operator\t{operator}", f"Project\t{project}",
            f"Description\t{description}", f"Date\t{DATE}", f"Time\t{_clock(START_CLOCK_S, comma)}",
            "***End_of_Header***\t", ""]


def _lvm_segment_header(n_channels: int, samples: int, clock_s: float, units: list[str], x0: float,
                        dt: float, comma: bool, notes: str = "") -> list[str]:
    def row(key: str, values: list[str]) -> str:
        return "\t".join([key] + values) + "\t"

    num = (lambda v, fmt: (fmt % v).replace(".", ",") if comma else fmt % v)
    lines = [row("Notes", [notes])] if notes else []
    lines += [row("Channels", [str(n_channels)] + [""] * (n_channels - 1)),
              row("Samples", [str(samples)] * n_channels),
              row("Date", [DATE] * n_channels),
              row("Time", [_clock(clock_s, comma)] * n_channels),
              row("Y_Unit_Label", units),
              row("X_Dimension", ["Time"] * n_channels),
              row("X0", [num(x0, "%.16E")] * n_channels),
              row("Delta_X", [num(dt, "%.6f")] * n_channels),
              "***End_of_Header***" + "\t" * (n_channels + 1)]
    return lines


def _stroke_comments(run: dict[str, np.ndarray], german: bool) -> dict[int, str]:
    """Row index -> comment text on the first moving row of each stroke."""
    stroke = run["stroke"]
    starts = np.flatnonzero((stroke >= 0) & (np.r_[-1, stroke[:-1]] != stroke))
    out = {}
    for i in starts:
        v_mm = abs(run["set_speed_m_s"][i]) * 1e3
        speed = f"{v_mm:g}".replace(".", ",") if german else f"{v_mm:g}"
        forward = run["set_speed_m_s"][i] > 0
        if german:
            out[int(i)] = f"{'Hinlauf' if forward else 'Rücklauf'} {speed} mm/s"
        else:
            out[int(i)] = f"{'forward' if forward else 'backward'} {speed} mm/s"
    return out


def write_de_untitled(path: Path, run: dict[str, np.ndarray]) -> Path:
    comma = True
    lines = _lvm_file_header(comma, "DIK Reibungsprüfstand", f"{COMPOUND} auf Granit fein",
                             "Reibungsmessung 0,1-100 mm/s, 0,26 MPa, 20 °C")
    comments = _stroke_comments(run, german=True)
    cols = [_fmt(run["time_s"], 4, comma), _fmt(run["temperature_C"], 2, comma),
            _fmt(run["position_m"] * 1e3, 5, comma), _fmt(run["normal_force_N"], 3, comma),
            _fmt(run["friction_force_N"], 3, comma)]
    for segment in (0, 1):
        rows = np.flatnonzero(run["segment"] == segment)
        rate = SAMPLE_RATE_HZ[SPEEDS_M_S[0 if segment == 0 else -1]]
        samples = len(rows) if segment == 0 else DE_WRONG_SAMPLES
        t0 = float(run["time_s"][rows[0]])
        lines += _lvm_segment_header(4, samples, START_CLOCK_S + t0, ["°C", "mm", "N", "N"],
                                     t0, 1.0 / rate, comma)
        lines.append("X_Value\tUntitled\tUntitled 1\tUntitled 2\tUntitled 3\tComment")
        for i in rows:
            row = "\t".join(c[i] for c in cols)
            lines.append(row + ("\t" + comments[i] if i in comments else ""))
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))
    return path


def write_channel_map(path: Path, run: dict[str, np.ndarray]) -> Path:
    pairs = [p.split(":", 1) for p in CHANNEL_MAP_DE.split(",")]
    lines = ["# Channel map of the DIK tribometer's LabVIEW program (its channels are 'Untitled N').",
             "# The tribometer reader uses <file stem>.channels.toml when no --option channels= is given.",
             "[channels]"] + [f'{key} = "{name}"' for key, name in pairs]
    lines += ["", "[units]  # would override the Y_Unit_Label of the file where it is wrong (here: the same)",
              'position = "mm"', 'normal_force = "N"', 'friction_force = "N"']
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_en_named(path: Path, run: dict[str, np.ndarray]) -> Path:
    comma = False
    lines = _lvm_file_header(comma, "DIK friction lab", f"{COMPOUND} on fine granite",
                             "friction run 0.1-100 mm/s, 0.26 MPa, 20 degC")
    comments = _stroke_comments(run, german=False)
    cols = [None, _fmt(run["position_m"] * 1e3, 5, comma),
            _fmt(run["measured_velocity_m_s"] * 1e3, 4, comma),
            _fmt(run["normal_force_N"], 3, comma), _fmt(run["friction_force_N"], 3, comma)]
    step = np.maximum(run["speed_step"], 0)
    for k, v_set in enumerate(SPEEDS_M_S):
        rows = np.flatnonzero(step == k)
        rate = SAMPLE_RATE_HZ[v_set]
        t0 = float(run["time_s"][rows[0]])
        lines += _lvm_segment_header(4, len(rows), START_CLOCK_S + t0, ["mm", "mm/s", "N", "N"],
                                     0.0, 1.0 / rate, comma, notes=f"speed step {v_set * 1e3:g} mm/s")
        lines.append("X_Value\tPosition\tVelocity\tNormal Force\tFriction Force\tComment")
        local_t = _fmt(run["time_s"][rows] - t0, 4, comma)
        for j, i in enumerate(rows):
            row = "\t".join([local_t[j]] + [c[i] for c in cols[1:]])
            lines.append(row + ("\t" + comments[i] if i in comments else ""))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_de_program(path: Path, run: dict[str, np.ndarray]) -> Path:
    comma = True
    lines = ["Linearer Reibungsprüfstand DIK - Messprogramm ReibMess 3.2",
             "Datum;12.03.2019", "Uhrzeit;10:15:02", f"Probe;{COMPOUND} (Block 15,2 x 15,2 mm)",
             "Substrat;Granit fein", "Temperatur;20 °C", "Normalkraft Soll;60 N", "",
             "Zeit;Weg;Normalkraft;Reibkraft;Temperatur", "s;mm;N;N;°C"]
    cols = [_fmt(run["time_s"], 4, comma), _fmt(run["position_m"] * 1e3, 5, comma),
            _fmt(run["normal_force_N"], 3, comma), _fmt(run["friction_force_N"], 3, comma),
            _fmt(run["temperature_C"], 2, comma)]
    lines += [";".join(c[i] for c in cols) for i in range(len(run["time_s"]))]
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("utf-8-sig"))
    return path


FILES = {
    "tribometer_de_untitled.lvm": write_de_untitled,
    "tribometer_de_untitled.channels.toml": write_channel_map,
    "tribometer_en_named.lvm": write_en_named,
    "tribometer_de_program.csv": write_de_program,
}


def write(out: Path, rng: np.random.Generator) -> list[Path]:
    """Write the three sample files into ``out`` from one noisy run drawn from ``rng``."""
    out = Path(out)
    run = simulate_run(rng)
    written = [writer(out / name, run) for name, writer in FILES.items()]
    # drawn after the run above, so adding these left the older files byte for byte as they were
    return written + write_prediction_runs(out, rng)


# --- the prediction runs: the sample compound on two substrates in four conditions ---------------
#
# Truth (issue 12; what the prediction tests compare with). The runs of H-CB40 at 0.26 MPa and
# 20 degC on the multi-indenter and on fine granite, each dry, in water, in water + 5 % soap and in
# soap, follow the hybrid model of thesis sections 4.5-4.7:
#
#     mu(v) = mu_hys(v) * h_c + alpha_c(v) * mu_adh(v),  mu_adh = tau_s(v) A_c(v) / sigma0,
#     tau_s(v) = TAU_S0_PA (1 + MODULUS_STEP / (1 + V_C_M_S / v)^N_EXPONENT)       (Eqs. 40, 110)
#
# * mu_hys(v) and A_c/A0 (v): ``HYSTERESIS_TRUTH``, at the four speeds 0.1-100 mm/s, linear in
#   log10 v in between:
#   - multi-indenter: computed by ``labfric.samplegen.hysteresis_truth`` (the transient from rest
#     marched in time with one internal variable per Prony term and the exact exponential update,
#     its own Polonsky-Keer elastic contact per time step and its own geometry, run until periodic;
#     it shares no code with labfric/contact/) for the thesis' H-CB40 (Table 18 Prony series with
#     G0 = 2 C10 / g_inf and Table 10's C10, at 20 degC: the material samplegen/ares.py writes the
#     DMA data from), incompressible, a 10 mm block bonded to a rigid back (the hysteresis step's
#     default), 0.26 MPa, on the multi-indenter of thesis 4.3.2, 1024 points per 2 mm period:
#     ``hysteresis_truth.resolution_check("multi_indenter", SPEEDS_M_S, 1024)``. Its error
#     estimate (1024 against 512 points): mu 0.30, 0.17, 0.16, 0.17 %; A_c/A0 1.7, 0.9, 1.0, 0.0 %
#     (the contact fraction counts grid points, 1/1024 = 1 % of it). Sliding H-CB40 over the same
#     substrate, labfric's spectral solver on the fitted Prony series of sample_data agrees to
#     0.13 % in mu (0.028808, 0.033652, 0.049422, 0.088851) - now a test of the solver and of the
#     chain DMA export -> master curve -> Prony fit -> hysteresis, not a copy of its output.
#     tests/samplegen/test_hysteresis_truth.py recomputes these numbers (slow) and checks the
#     reference against Hunter's closed form for an SLS (fast);
#   - granite: computed by ``labfric.samplegen.hysteresis_steady_truth`` (steady sliding in the
#     substrate's frame: each Fourier mode of the pressure meets the rubber's complex modulus at
#     omega = k v, u_k = c_k p_k / M*(k v) with the incompressible bonded layer's c_k (Carbone &
#     Putignano 2013, Carbone & Mangialardi 2008); the unilateral contact solved by splitting off the
#     storage-modulus compliance and iterating samplegen's own Polonsky-Keer contact to the fixed
#     point; it shares no code with labfric/contact/ or labfric/models/) for the same material
#     (Table 18 at 20 degC), block (10 mm, bonded, nu = 1/2) and pressure, on the granite as the
#     scene's ``hysteresis_granite`` step reads ``profilometer_gwyddion.txt`` (the line through the
#     end points removed, 4095 samples = 102.375 mm one period, band-limited between the samples),
#     131072 points per period; the ladder 16384 ... 131072 is stored with it (``ladder("granite",
#     SPEEDS_M_S, 131072, rungs=4)``, 0.5-10 min per rung and speed on a busy core). Error estimate
#     (the Richardson tail of the last three rungs, the larger rung difference where they do not
#     shrink geometrically, at least the gap to mu from the dissipated power):
#     mu 0.13, 0.044, 0.030, 0.096 %;
#     A_c/A0 0.43, 0.46, 1.6, 0.32 % (it counts grid points and converges slowly, ~1 % per doubling).
#     The reference is checked against a sine in full contact, Hunter's SLS cylinder and the
#     march's multi-indenter values (within 0.03-0.14 %, inside the march's estimates):
#     tests/samplegen/test_hysteresis_steady_truth.py. What it assumes like the step: linear
#     viscoelasticity at small slopes (the granite's reach ~1 in the contact), an infinitely long
#     block, no inertia; so it tests the numerics and the chain DMA export -> master curve -> Prony
#     fit -> hysteresis, not the small-strain assumption. Against it, labfric's step (the scene's
#     Prony fit, 65536 points) is lower by 0.31, 0.08, 0.10, 0.33 % in mu (its
#     estimates 0.42, 0.63, 0.27, 0.17 %: at 100 mm/s beyond both estimates, 0.27 % of it from the
#     fitted series, which no resolution estimate covers) and 0.3-0.6 % in A_c/A0; on the Table 18 series
#     (``labfric analyze hysteresis profilometer_gwyddion.txt --param material=table18:H-CB40``)
#     labfric's spectral solver reproduces this reference's 65536-point rung to 5e-5 (0.026769,
#     0.032374, 0.055228, 0.113597): the same discrete problem solved by two codes, so the step's
#     difference is its material chain and its resolution. (The march of ``hysteresis_truth`` cannot
#     reach this resolution: at 10 mm/s on 4096 points it gave 0.0324, its step dx/v puts the
#     grid-scale harmonics at omega dt = pi, where its linear-in-time history is poor);
# * MODULUS_STEP = 1 / g_inf of the thesis' Table 18 series of H-CB40 (THESIS_G_INF = 1 - sum g_i,
#   the glassy-to-rubbery step G0 / G_inf). PRONY_G_INF is what the scene's ``prony`` step fits to
#   the DMA export (1.8 % higher): an input for model-side tests and benchmarks, not part of the truth;
# * alpha_c: 1 dry; 0 in water + soap and in soap (the thesis treats both as pure hysteresis,
#   section 4.7: "near zero"); in water ``ALPHA_WATER_TRUTH``, written from the thesis' reported
#   behaviour (section 4.5.2, Figs. 178 and 180), independent of labfric's wet model: on the
#   multi-indenter "around 10 % and 35 % depending on the sliding speed", decreasing "for large speeds
#   because of the reducing time for the water to squeeze out", i.e. 0.35 at 0.1 mm/s falling to
#   0.10 at 100 mm/s, the fall concentrated in the fast decades; on fine granite "a flatter trend
#   with the sliding speed". The figures' values are not in the text, so the anchor values per decade
#   are a reading of that description, not data: multi-indenter 0.35, 0.33, 0.25, 0.10; granite 0.33,
#   0.31, 0.27, 0.20 (the same level at low speed, about half the fall), linear in log10 v between
#   the anchors and held outside them;
# * h_c: 1, except soap: SOAP_HYSTERESIS_FACTOR (soap masks the finest scales, physics.md section 5),
#   a deviation from the hybrid model that the prediction is expected to show as its soap error;
# * every stroke's mu scatters by STROKE_SCATTER_REL (normal, relative, per stroke) on top of the
#   per-sample noise of the run above (1 % + sensor noise + a ripple at the substrate wavelength);
# * preconditioning: PRECONDITION_CYCLES forward/backward cycles at PRECONDITION_SPEED_M_S before
#   the speed programme, the first one PRECONDITION_EXCESS higher, each next one
#   PRECONDITION_DECAY of the previous excess (the virgin Mullins softening); they are in the
#   file like in a real export, so friction_curve counts them in its 10 mm/s group (+1.1 % there
#   at most, below the measured scatter);
# * speed programme PREDICTION_SPEEDS_M_S, one forward and one backward stroke each of
#   PREDICTION_STROKE_M, sampled at 100 samples per stroke (the rate switches with the speed), each
#   stroke starting with the stick phase and static peak of the run above, rests of
#   PREDICTION_REST_SAMPLES samples between strokes.
#
# Files ``tribometer_<substrate>_<condition>.csv`` (condition with '+' as '_'): English CSV, comma
# separated, decimal point, a few 'key,value' lines, then names and units rows.

PREDICTION_SUBSTRATES = ("multi_indenter", "granite")
PREDICTION_CONDITIONS = ("dry", "water", "water+soap", "soap")
HYSTERESIS_TRUTH = {
    # labfric.samplegen.hysteresis_truth.resolution_check("multi_indenter", SPEEDS_M_S, 1024)
    "multi_indenter": {"speeds_m_s": (1e-4, 1e-3, 1e-2, 1e-1),
                       "mu_hys": (0.028844581363179567, 0.03365094918260679, 0.04936309553170194,
                                  0.08882609224086511),
                       "contact_area_fraction": (0.11328125, 0.1083984375, 0.1005859375, 0.087890625),
                       "method": "labfric.samplegen.hysteresis_truth (time march, independent of labfric.contact)",
                       "points": 1024,
                       "mu_error_estimate": (0.0029826, 0.0017208, 0.0015835, 0.0016936),
                       "area_error_estimate": (0.017241, 0.0090090, 0.0097087, 0.0)},
    # labfric.samplegen.hysteresis_steady_truth.ladder("granite", SPEEDS_M_S, 131072, rungs=4)
    "granite": {"speeds_m_s": (1e-4, 1e-3, 1e-2, 1e-1),
                "mu_hys": (0.026766346008411962, 0.03238672700339977, 0.05525005662144063,
                           0.11366553437841663),
                "contact_area_fraction": (0.1736602783203125, 0.15594482421875, 0.13199615478515625,
                                          0.09412384033203125),
                "mu_hys_energy": (0.02677038491956963, 0.03239045035246136, 0.05526676721641256,
                                  0.11369022201155357),
                "method": "labfric.samplegen.hysteresis_steady_truth (steady sliding, independent of "
                          "labfric.contact)",
                "points": 131072, "grids": (16384, 32768, 65536, 131072),
                "mu_per_grid": (  # one row per speed: 16384, 32768, 65536, 131072 points
                    (0.026620617883008988, 0.026735246333727255, 0.0267694492818394, 0.026766346008411962),
                    (0.0321708162872879, 0.032373580272838036, 0.03237244791800426, 0.03238672700339977),
                    (0.054946285993355305, 0.05507770497540593, 0.05522782047281409, 0.05525005662144063),
                    (0.11266887262900419, 0.11348472745001235, 0.11359674371836544, 0.11366553437841663),
                ),
                "area_per_grid": (  # one row per speed: 16384, 32768, 65536, 131072 points
                    (0.17889404296875, 0.17596435546875, 0.1744232177734375, 0.1736602783203125),
                    (0.16094970703125, 0.158416748046875, 0.15673828125, 0.15594482421875),
                    (0.138427734375, 0.13470458984375, 0.1330718994140625, 0.13199615478515625),
                    (0.10137939453125, 0.097137451171875, 0.094818115234375, 0.09412384033203125),
                ),
                "mu_error_estimate": (0.0012778, 0.00044089, 0.00030245, 0.00096314),
                "area_error_estimate": (0.0043071, 0.0045617, 0.015741, 0.0031513)},
}
THESIS_G_INF = 0.0103911909  # 1 - sum of Table 18's g_i (H-CB40)
PRONY_G_INF = 0.010580836625933975  # the scene's prony step (labfric's fit): not used by the truth
MODULUS_STEP = 1.0 / THESIS_G_INF
TAU_S0_PA = 0.035e6
V_C_M_S = 1e-3
N_EXPONENT = 0.5
ALPHA_WATER_SPEEDS_M_S = (1e-4, 1e-3, 1e-2, 1e-1)
ALPHA_WATER_TRUTH = {"multi_indenter": (0.35, 0.33, 0.25, 0.10), "granite": (0.33, 0.31, 0.27, 0.20)}
SOAP_HYSTERESIS_FACTOR = 0.95
STROKE_SCATTER_REL = 0.015
PRECONDITION_CYCLES = 6
PRECONDITION_SPEED_M_S = 0.01
PRECONDITION_EXCESS = 0.06
PRECONDITION_DECAY = 0.3
PREDICTION_SPEEDS_M_S = (1e-4, 3.16e-4, 1e-3, 3.16e-3, 1e-2, 3.16e-2, 1e-1)
PREDICTION_STROKE_M = 0.01
PREDICTION_SAMPLES_PER_STROKE = 100
PREDICTION_REST_SAMPLES = 8


def _log_interp(v, speeds, values):
    return np.interp(np.log10(np.asarray(v, float)), np.log10(speeds), values)


def mu_hys_truth(substrate: str, v):
    t = HYSTERESIS_TRUTH[substrate]
    return _log_interp(v, t["speeds_m_s"], t["mu_hys"])


def contact_area_truth(substrate: str, v):
    t = HYSTERESIS_TRUTH[substrate]
    return _log_interp(v, t["speeds_m_s"], t["contact_area_fraction"])


def mu_adh_truth(substrate: str, v):
    v = np.asarray(v, float)
    tau = TAU_S0_PA * (1.0 + MODULUS_STEP * (1.0 + V_C_M_S / v) ** -N_EXPONENT)
    return tau * contact_area_truth(substrate, v) / NOMINAL_PRESSURE_PA


def alpha_truth(condition: str, v, substrate: str = "multi_indenter"):
    """The truth's dry-patch fraction of ``condition`` on ``substrate`` at speed ``v`` (see above)."""
    v = np.asarray(v, float)
    if condition == "dry":
        return np.ones(v.shape)
    if condition == "water":
        return _log_interp(v, ALPHA_WATER_SPEEDS_M_S, ALPHA_WATER_TRUTH[substrate])
    return np.zeros(v.shape)


def mu_condition_truth(substrate: str, condition: str, v, thermal: bool = True):
    """The truth's friction coefficient of ``substrate`` in ``condition`` at speed ``v`` (m/s); the
    dry runs with their frictional heating (``thermal=False``: the isothermal dry truth)."""
    if condition == "dry" and thermal:
        mu = dry_heating_truth(substrate, v)["mu"]
        return mu if np.ndim(v) else mu[0]
    factor = SOAP_HYSTERESIS_FACTOR if condition == "soap" else 1.0
    return mu_hys_truth(substrate, v) * factor + alpha_truth(condition, v, substrate) * mu_adh_truth(substrate, v)


# --- frictional heating of the dry runs (issue 19) ------------------------------------------------
#
# Truth (what the dry files follow; written from the equations below, not from labfric's output).
# The heating acts at every speed; it changes the dry friction by about 1 % at 0.1 mm/s and 2-9 %
# from 0.3 mm/s up (the steep tau_s(v) below v_c turns even 1-2 K into several per cent).
# All frictional work P = mu sigma0 v (W/m^2) becomes heat at the contacts (Persson, J. Phys.:
# Condens. Matter 18 (2006) 7789) and leaves by two paths that meet at the contact temperature (two
# thermal resistances in parallel, per nominal area): the rubber path, the flash constriction
# R_flash (below, per W/m^2) in series with the block's background R_rubber; the substrate path,
# R_sub = 1/h + the substrate sliding under the block (below) + the substrate's static constriction
# into the same contacts (the flash series at v = 0 with the substrate's K and k: the contacts do
# not move over it). The rubber takes the share R_sub / (R_flash + R_rubber + R_sub) of P; the
# flash and the background are that share's. Rubber: K = THERMAL_K, k = K / (rho c) (thesis Table 17).
# * flash temperature: the contacts are bands of half-width l = (A_c/A0) p / 2, one per period p =
#   THERMAL_CONTACT_PERIOD_M (2 mm on the multi-indenter; 0.2 mm on granite - its micro scale, an
#   assumption), carrying q = P / (A_c/A0), in the rubber sliding past at v. The quasi-steady
#   field of the periodic array is the Fourier series of the flux: harmonic k_n = 2 pi n / p rises
#   at the surface by q_n / (K m_n), m_n = sqrt(k_n^2 + i k_n v / k), q_n = P sinc(k_n l); the flash
#   is its mean over a contact without the n = 0 (uniform) term:
#   2 P / K sum_n sinc(k_n l)^2 Re(1 / m_n) (Carslaw & Jaeger 1959; for one contact at high Peclet
#   it is Jaeger's moving band, Proc. R. Soc. N.S.W. 76 (1942) 203);
# * background: the block's surface under P for the sliding time t = THERMAL_SLIDING_DISTANCE_M / v
#   (both strokes of a speed step), its time mean (4/3) P sqrt(k t / pi) / K, in parallel with the
#   path through the interface conductance h = THERMAL_CONDUCTANCE (Table 17) into the substrate
#   sliding past the block: Jaeger's band of half the block length (``_jaeger_band_mean``, by
#   quadrature) with the substrate's THERMAL_SUBSTRATE (aluminium: Table 17; granite: Incropera &
#   DeWitt Table A.3, Barre granite);
# * the contacts (adhesion, tau_s) are at background + flash; the bulk (mu_hys and A_c) at
#   background + g flash, g = (delta/d)(1 - exp(-d/delta)) the mean of a flash decaying over the
#   penetration depth delta = sqrt(k 2 l / v) over the dissipation's mean depth d =
#   THERMAL_DISSIPATION_DEPTH_M (about period / (4 pi) of the deformed scale);
# * shift from the test temperature TEMPERATURE_C to T: WLF of thesis Table 8 (H-CB40: C1 = 4.87,
#   C2 = 70.25 K at 20 degC) horizontally, Arrhenius of Table 9 (E_a = 2.34 / 5.39 kJ/mol for G' /
#   G'') vertically, b_T = exp(E_a/R (1/T0 - 1/T)) (the modulus at T is G(a_T w) / b_T);
# * mu(v) = mu_hys(a_b v) b'_b / b''_b + tau_s(a_i v) / b'_i * A_c(a_b v) b'_b^(1/2) / sigma0 (the loss
#   tangent's vertical shift on mu_hys, the modulus' on tau_s, A_c ~ (p/E)^(1/2) of a line contact),
#   mu_hys, A_c and tau_s of the isothermal truth above, solved for the temperatures by iteration to
#   1e-9 K.
THERMAL_K = 0.23
THERMAL_DIFFUSIVITY = 0.23 / (1880.0 * 1200.0)
THERMAL_CONDUCTANCE = 150.0
THERMAL_CONTACT_PERIOD_M = {"multi_indenter": 2e-3, "granite": 2e-4}
THERMAL_DISSIPATION_DEPTH_M = {"multi_indenter": 1.7e-4, "granite": 2.2e-4}
THERMAL_SUBSTRATE = {"multi_indenter": (205.0, 205.0 / (910.0 * 2700.0)), "granite": (2.79, 1.37e-6)}
THERMAL_BLOCK_LENGTH_M = 15.2e-3
THERMAL_SLIDING_DISTANCE_M = 2 * PREDICTION_STROKE_M
WLF_C1, WLF_C2 = 4.87, 70.25
EA_STORAGE_J_MOL, EA_LOSS_J_MOL = 2.34e3, 5.39e3


def _jaeger_band_mean(q: float, l: float, v: float, K: float, k: float) -> float:
    """Mean rise over a band (half-width l, flux q) on a half-space (K, k) sliding past at v:
    q/(2 l pi K) (2k/v)^2 int_0^S (S - s) 2 cosh(s) K0(s) ds, S = l v / k (Jaeger 1942)."""
    from scipy.integrate import quad
    from scipy.special import k0e

    S = l * v / k
    # 2 cosh(s) K0(s) = k0e(s) (1 + exp(-2 s)); log singularity at 0, sqrt decay: split at 1
    f = lambda s: (S - s) * k0e(s) * (1.0 + np.exp(-2.0 * s))  # noqa: E731
    integral = sum(quad(f, a, b, limit=400)[0] for a, b in ((0.0, min(S, 1.0)), (min(S, 1.0), S)) if b > a)
    return q / (2.0 * l * np.pi * K) * (2.0 * k / v) ** 2 * integral


def _periodic_flash(P: float, area: float, p: float, v: float, K: float = THERMAL_K,
                    k_d: float = THERMAL_DIFFUSIVITY) -> float:
    """2 P / K sum_n sinc(k_n l)^2 Re(1/m_n) over 60/area harmonics (the tail is below 0.3 %), in a
    half-space of conductivity K and diffusivity k_d (the rubber's unless given) sliding at v."""
    n = np.arange(1, int(60 / area) + 1)
    k = 2.0 * np.pi * n / p
    m = np.sqrt(k * k + 1j * k * v / k_d)
    sinc = np.sin(k * area * p / 2.0) / (k * area * p / 2.0)
    return float(2.0 * P / K * np.sum(sinc ** 2 * (1.0 / m).real))


def _shift(rise):
    T0 = TEMPERATURE_C
    wlf = lambda T: -WLF_C1 * (T - 20.0) / (WLF_C2 + T - 20.0)  # noqa: E731
    aT = 10.0 ** (wlf(T0 + rise) - wlf(T0))
    inv = 1.0 / (T0 + 273.15) - 1.0 / (T0 + 273.15 + rise)
    return aT, np.exp(EA_STORAGE_J_MOL / 8.314462618 * inv), np.exp(EA_LOSS_J_MOL / 8.314462618 * inv)


def dry_heating_truth(substrate: str, v) -> dict:
    """The dry truth with its heating at speeds ``v``: ``mu``, ``mu_isothermal``, the contact
    (``interface_K``) and bulk (``bulk_K``) temperature rises, ``flash_K``, ``background_K``."""
    v = np.atleast_1d(np.asarray(v, float))
    out = {key: np.zeros(v.shape) for key in ("mu", "mu_isothermal", "interface_K", "bulk_K", "flash_K", "background_K")}
    for j, speed in enumerate(v):
        tau = lambda s: TAU_S0_PA * (1.0 + MODULUS_STEP * (1.0 + V_C_M_S / s) ** -N_EXPONENT)  # noqa: E731
        # the background's resistances depend on the speed alone: once per speed, not per iteration
        r_rubber = 4.0 / 3.0 * np.sqrt(THERMAL_DIFFUSIVITY * THERMAL_SLIDING_DISTANCE_M / speed / np.pi) / THERMAL_K
        r_sub = 1.0 / THERMAL_CONDUCTANCE + _jaeger_band_mean(1.0, THERMAL_BLOCK_LENGTH_M / 2.0, speed,
                                                              *THERMAL_SUBSTRATE[substrate])
        Ti = Tb = 0.0
        for _ in range(500):
            a_b, bs_b, bl_b = _shift(Tb)
            a_i, bs_i, _ = _shift(Ti)
            area = float(contact_area_truth(substrate, a_b * speed)) * bs_b ** 0.5
            mu = (float(mu_hys_truth(substrate, a_b * speed)) * bs_b / bl_b
                  + tau(a_i * speed) / bs_i * area / NOMINAL_PRESSURE_PA)
            P = mu * NOMINAL_PRESSURE_PA * speed
            period = THERMAL_CONTACT_PERIOD_M[substrate]
            l = area * period / 2.0
            r_flash = _periodic_flash(1.0, area, period, speed)
            r_sub_contacts = r_sub + _periodic_flash(1.0, area, period, 0.0, *THERMAL_SUBSTRATE[substrate])
            into_rubber = P * r_sub_contacts / (r_flash + r_rubber + r_sub_contacts)
            flash, background = r_flash * into_rubber, r_rubber * into_rubber
            delta = np.sqrt(THERMAL_DIFFUSIVITY * 2.0 * l / speed)
            x = THERMAL_DISSIPATION_DEPTH_M[substrate] / delta
            new_i, new_b = background + flash, background + flash * -np.expm1(-x) / x
            done = abs(new_i - Ti) < 1e-9 and abs(new_b - Tb) < 1e-9
            Ti, Tb = new_i, new_b
            if done:
                break
        out["mu"][j], out["interface_K"][j], out["bulk_K"][j] = mu, Ti, Tb
        out["flash_K"][j], out["background_K"][j] = flash, background
        out["mu_isothermal"][j] = float(mu_condition_truth(substrate, "dry", speed, thermal=False))
    return out


def simulate_condition_run(substrate: str, condition: str, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """One run of the prediction set: preconditioning, then the speed programme (see above)."""
    cols: dict[str, list] = {k: [] for k in ("time_s", "position_m", "velocity_m_s", "true_friction_force_N")}
    t_now, x_now, force_at_stop, t_stop = 0.0, 0.0, 0.0, 0.0
    strokes = [(PRECONDITION_SPEED_M_S, 1.0 + PRECONDITION_EXCESS * PRECONDITION_DECAY ** k)
               for k in range(PRECONDITION_CYCLES) for _ in (0, 1)]
    strokes += [(v, 1.0) for v in PREDICTION_SPEEDS_M_S for _ in (0, 1)]
    for k, (v_set, excess) in enumerate(strokes):
        direction = 1 if k % 2 == 0 else -1
        duration_est = PREDICTION_STROKE_M / v_set
        rate = PREDICTION_SAMPLES_PER_STROKE / duration_est
        t = t_now + np.arange(PREDICTION_REST_SAMPLES) / rate
        add_f = force_at_stop * np.exp(-(t - t_stop) / RELAXATION_TIME_S)
        for key, val in (("time_s", t), ("position_m", np.full(len(t), x_now)), ("velocity_m_s", np.zeros(len(t))),
                         ("true_friction_force_N", add_f)):
            cols[key].append(val)
        t_now = t[-1] + 1.0 / rate
        force_now = force_at_stop * np.exp(-(t_now - t_stop) / RELAXATION_TIME_S)
        ramp = max(v_set / ACCELERATION_M_S2, MIN_RAMP_TIME_S)
        cruise = (PREDICTION_STROKE_M - v_set * ramp) / v_set
        duration = 2 * ramp + cruise
        ts = np.arange(0.0, duration, 1.0 / rate)
        acc = v_set / ramp
        s = np.where(ts < ramp, 0.5 * acc * ts**2,
                     np.where(ts < ramp + cruise, 0.5 * acc * ramp**2 + v_set * (ts - ramp),
                              PREDICTION_STROKE_M - 0.5 * acc * np.clip(duration - ts, 0, None) ** 2))
        v = np.where(ts < ramp, acc * ts, np.where(ts < ramp + cruise, v_set, acc * (duration - ts)))
        mu = float(mu_condition_truth(substrate, condition, v_set)) * excess * (1.0 + STROKE_SCATTER_REL * rng.standard_normal())
        f_static = (1.0 + STATIC_OVERSHOOT) * mu * NORMAL_FORCE_N
        s_slip = max(f_static - direction * force_now, 0.0) / STICK_STIFFNESS_N_M
        stick = force_now + direction * STICK_STIFFNESS_N_M * s
        slip = direction * mu * NORMAL_FORCE_N * (1.0 + STATIC_OVERSHOOT * np.exp(-np.clip(s - s_slip, 0, None) / SLIP_DECAY_LENGTH_M))
        f = np.where(s < s_slip, stick, slip)
        for key, val in (("time_s", t_now + ts), ("position_m", x_now + direction * s), ("velocity_m_s", direction * v),
                         ("true_friction_force_N", f)):
            cols[key].append(val)
        t_stop = t_now + duration
        force_at_stop = f[-1]
        t_now = t_now + len(ts) / rate
        x_now = x_now + direction * PREDICTION_STROKE_M
    run = {k: np.concatenate(v) for k, v in cols.items()}
    n = len(run["time_s"])
    true_f = run["true_friction_force_N"]
    ripple = RIPPLE_REL * np.abs(true_f) * np.sin(2 * np.pi * np.abs(run["position_m"]) / RIPPLE_WAVELENGTH_M)
    noise_f, noise_fs, noise_n, noise_x, noise_v, noise_T = rng.standard_normal((6, n))
    run["friction_force_N"] = (true_f * (1 + FRICTION_NOISE_REL * noise_f) + ripple + FRICTION_OFFSET_N
                               + FRICTION_SENSOR_NOISE_N * noise_fs)
    run["normal_force_N"] = NORMAL_FORCE_N + NORMAL_FORCE_NOISE_N * noise_n
    v = run["velocity_m_s"]
    run["measured_velocity_m_s"] = v + (VELOCITY_NOISE_REL * np.abs(v) + VELOCITY_NOISE_M_S) * noise_v
    run["position_m"] = run["position_m"] + POSITION_NOISE_M * noise_x
    run["temperature_C"] = TEMPERATURE_C + TEMPERATURE_NOISE_K * noise_T
    return run


def prediction_file_name(substrate: str, condition: str) -> str:
    return f"tribometer_{substrate}_{condition.replace('+', '_')}.csv"


def write_condition_run(path: Path, substrate: str, condition: str, run: dict[str, np.ndarray]) -> Path:
    lines = ["# DIK linear friction tester, prediction set (labfric sample data)",
             f"sample,{COMPOUND} (block 15.2 x 15.2 mm)", f"substrate,{substrate.replace('_', '-')}",
             f"lubricant,{condition}", f"nominal pressure,{NOMINAL_PRESSURE_PA:.0f} Pa", "",
             "time,position,velocity,normal force,friction force,temperature", "s,mm,mm/s,N,N,°C"]
    cols = [_fmt(run["time_s"], 4, False), _fmt(run["position_m"] * 1e3, 5, False),
            _fmt(run["measured_velocity_m_s"] * 1e3, 5, False), _fmt(run["normal_force_N"], 3, False),
            _fmt(run["friction_force_N"], 3, False), _fmt(run["temperature_C"], 2, False)]
    lines += [",".join(c[i] for c in cols) for i in range(len(run["time_s"]))]
    path.write_bytes(("\n".join(lines) + "\n").encode("utf-8"))
    return path


def write_prediction_runs(out: Path, rng: np.random.Generator) -> list[Path]:
    written = []
    for substrate in PREDICTION_SUBSTRATES:
        for condition in PREDICTION_CONDITIONS:
            run = simulate_condition_run(substrate, condition, rng)
            written.append(write_condition_run(out / prediction_file_name(substrate, condition), substrate, condition, run))
    return written
