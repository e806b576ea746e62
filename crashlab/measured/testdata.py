"""Measured crash-test data: a test folder with a ``test.yaml`` metadata file and its curves.

Test folder format
==================

One folder per test; the folder holds ``test.yaml`` and the curve files it names (CSV files,
an ISO-MME test, or both). Paths in ``test.yaml`` are relative to it. Quantities carry their
unit (``"20 ms"``, ``"10 kHz"``), read with pint as in scenario files (``g`` is standard
gravity where an acceleration is meant). ::

    name: lab_A_T1234                      # optional, default: the folder name
    scenario: ../../scenarios/rear_33kmh.yaml   # optional: the scenario this test validates
    source: "Lab A, report T1234 (2024), sled test, BioRID II"   # where the data come from
    time_zero:                             # how the file's time relates to the simulation's
      mode: first_contact                  # first_contact | offset | search
      offset: 0 ms                         # added to the file time (see below)
      search_window: 20 ms                 # mode search: largest shift tried either way
    sample_rate: 10 kHz                    # optional: checked against every channel
    filter_class: CFC1000                  # optional default: filter already applied
    overrides: ["collision.striker_speed=34 km/h"]   # optional scenario --set overrides
    csv: {delimiter: ";", decimal: ",", skip_rows: 2, unit_row: true}  # optional defaults
    channel_defaults: {file: curves.csv, time_column: "Time", time_unit: ms}  # optional
    channels:                              # crashlab quantity -> where its curve is
      head_acceleration_x:
        file: curves.csv                   # CSV: .csv .txt .tsv .dat (or format: csv)
        column: "Head AX"                  # header name, or a 0-based column index
        unit: g
        time_column: "Time"                # default: the first column
        time_unit: ms                      # default: s
        filter_class: CFC1000              # CFC60/180/600/1000, ISO letter A-D, unfiltered
      head_acceleration_z:
        file: curves.csv
        column: "Head AZ"
        unit: g
        sign: -1                           # SAE J211 dummy z is down, crashlab's head z is up
      vehicle_1_velocity_x:
        file: iso/T1234.mme                # ISO-MME: the .mme file or its folder
        code: 10VEHCCG0000VEX0             # channel, laboratory or customer channel code
        unit: km/h                         # optional for ISO-MME: overrides the header unit
        scale: 1.0                         # optional factor applied before the unit

Time zero. ``first_contact``: the file's t = 0 is the first contact of the vehicles (or of the
sled pulse), and is put on the simulation's first-contact time; ``offset`` is then added.
``offset``: simulation time = file time + ``offset``. ``search``: the shift is searched within
``+-search_window`` around the ``offset`` alignment, and the one found is reported. The
validation step applies this; here it is only read and checked.

Every channel is converted to SI with the unit spellings of ``RunResult.units`` (``m/s^2``,
``m/s``, ``N``, ``N*m``, ``deg``, ``m``, ``s``): value_SI = sign * scale * value * unit. A
quantity crashlab knows (see :func:`expected_unit`) must have a unit of the right dimension.
Time must be strictly increasing, every sample finite, time and value columns equally long,
and the stated sample rate (test or channel ``sample_rate``) within 1 % of the data's.
Anything else raises :class:`~crashlab.errors.MeasuredDataError` naming the file and field.

An optional ``video:`` section names the test's camera frames and their calibration; it is
read and checked by crashlab.measured.video (its docstring gives the format).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from crashlab.errors import MeasuredDataError, ScenarioError
from crashlab.measured import csvcurves, isomme
from crashlab.measured.video import VideoSpec, read_video_spec
from crashlab.scenario.loader import Override
from crashlab.scenario.units import parse_quantity
from crashlab.scenario.yamlsafe import YamlProblem, read_yaml_file, short_repr

METADATA_FILE = "test.yaml"
TIME_ZERO_MODES = ("first_contact", "offset", "search")
MAX_SEARCH_WINDOW = 1.0  # [s]
MAX_OFFSET = 1000.0  # [s]
# SI magnitudes beyond any crash measurement (1e8 g, a giganewton): an overflow in waiting
MAX_ABS_VALUE = 1e9
TIME_UNIT_RANGE = (1e-9, 1e4)  # [s per unit]: ns to hours-and-more
MIN_SAMPLE_INTERVAL = 1e-8  # [s]: 100 MHz
SAMPLE_RATE_RTOL = 0.01  # a stated 10 kHz passes data at 9.9-10.1 kHz (rounded intervals)
CHANNEL_KEYS = {
    "file",
    "format",
    "column",
    "code",
    "unit",
    "time_column",
    "time_unit",
    "filter_class",
    "scale",
    "sign",
    "sample_rate",
    "csv",
}
CSV_SUFFIXES = (".csv", ".txt", ".tsv", ".dat")
# SI spellings in the order tried for a quantity crashlab does not know
SI_UNITS = ("m/s^2", "m/s", "N", "N*m", "m", "s", "deg")
# Spellings seen in lab files that pint reads differently or not at all
_EXAMPLE_UNITS = {
    "m/s^2": "g, m/s^2",
    "rad/s^2": "rad/s^2, deg/s^2",
    "m/s": "km/h, m/s",
    "N": "kN, N",
    "N*m": "Nm, N*m",
    "m": "mm, m",
    "s": "ms, s",
    "deg": "deg, rad",
    "Hz": "kHz, Hz",
}
UNIT_ALIASES = {
    "Nm": "N*m",
    "kNm": "kN*m",
    "°": "deg",
    "G": "g",
    "G's": "g",
    "g's": "g",
    "m/s²": "m/s^2",
    "m/s2": "m/s^2",
    "m/sec^2": "m/s^2",
    "sec": "s",
    "msec": "ms",
}


@dataclass
class Channel:
    """One measured curve, in SI, with where it came from."""

    quantity: str  # crashlab quantity it is compared with, e.g. "head_acceleration_x"
    time: np.ndarray  # [s], strictly increasing, time zero as in the file
    values: np.ndarray  # SI (converted with pint from source_unit)
    unit: str  # SI unit, spelled as in RunResult.units
    source_unit: str  # unit as written in the file (or the metadata)
    code: str | None  # ISO-MME channel code if any
    filter_class: str | None  # filter already applied ("CFC1000"), None if unknown/unfiltered
    source: str  # file path it was read from


@dataclass
class MeasuredTest:
    """A test folder as read: metadata and channels by quantity."""

    folder: Path
    name: str
    scenario: Path | None  # scenario it validates (resolved against the metadata file)
    source: str  # where the data come from (lab, report, DOI)
    time_zero: dict  # {"mode": ..., "offset": float [s], "search_window": float [s]}
    channels: dict[str, Channel]
    overrides: list[str]
    metadata_file: Path
    meta: dict  # everything else in the metadata file
    video: VideoSpec | None = None  # the optional ``video:`` section (crashlab.measured.video)


# ------------------------------------------------------------------------------ units


def expected_unit(quantity: str) -> str | None:
    """The SI unit (RunResult spelling) of a crashlab quantity name, None if not recognised.

    Follows the column naming of :class:`~crashlab.result.RunResult`: ``*_deg`` degrees,
    ``*acceleration*`` m/s^2, ``*velocity*`` m/s, ``*moment*`` N*m, ``contact_*``,
    ``*force*``, ``*shear*`` and ``*tension*`` N, displacements, strokes and
    ``*_x``/``*_y``/``*_z`` positions m.
    """
    q = quantity.lower()
    if q == "time":
        return "s"
    if q.endswith("_deg"):
        return "deg"
    if "angular_acceleration" in q:
        return "rad/s^2"
    if "acceleration" in q:
        return "m/s^2"
    if "velocity" in q or "delta_v" in q or q.endswith("_speed"):
        return "m/s"
    if "moment" in q:
        return "N*m"
    if q.startswith("contact_") or any(w in q for w in ("force", "shear", "tension")):
        return "N"
    if "displacement" in q or "stroke" in q or q.endswith(("_x", "_y", "_z")):
        return "m"
    return None


_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
_SUPERSCRIPT_POWER = re.compile(r"[⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+")
# "s2", "m / s2", "s-2" (pyisomme, many lab files): a letter directly followed by a power
_BARE_POWER = re.compile(r"(?<=[A-Za-z])(-?[1-4])(?![0-9.])")


def _unit_text(unit: str) -> str:
    """A unit as written in lab files, pint or pyisomme, in a spelling pint reads."""
    text = unit.strip()
    text = UNIT_ALIASES.get(text, text)
    text = text.replace("µ", "u").replace("μ", "u").replace("·", "*").replace("⋅", "*")
    text = _SUPERSCRIPT_POWER.sub(lambda m: "^" + m.group(0).translate(_SUPERSCRIPTS), text)
    return _BARE_POWER.sub(r"^\1", text)


def si_factor(unit: str, si_unit: str, *, file: Path | str, field: str) -> float:
    """Factor taking values in ``unit`` to ``si_unit`` (``"g"`` -> 9.80665 for m/s^2).

    Raises:
        MeasuredDataError: unknown unit, or a unit of another dimension than ``si_unit``.
    """
    if not isinstance(unit, str) or not unit.strip():
        raise MeasuredDataError(
            f"missing unit: expected a unit of {si_unit}", file=file, field=field
        )
    try:
        return parse_quantity(f"1 {_unit_text(unit)}", si_unit, file=None, field=None)
    except ScenarioError as exc:
        if "unknown unit" in exc.detail or "cannot read" in exc.detail:
            problem = f"unknown unit '{unit}'"
        else:
            problem = f"unit '{unit}' has the wrong dimension"
        example = _EXAMPLE_UNITS.get(si_unit, si_unit)
        raise MeasuredDataError(
            f"{problem}: expected a unit of {si_unit} (e.g. {example})",
            file=file,
            field=field,
        ) from None


def to_si(unit: str, quantity: str, *, file: Path | str, field: str) -> tuple[float, str]:
    """(factor, SI unit) for ``unit``; the SI unit is the quantity's if crashlab knows it."""
    known = expected_unit(quantity)
    if known is not None:
        return si_factor(unit, known, file=file, field=field), known
    for candidate in SI_UNITS:
        try:
            return si_factor(unit, candidate, file=file, field=field), candidate
        except MeasuredDataError:
            continue
    raise MeasuredDataError(
        f"unit '{unit}' is not a unit of {', '.join(SI_UNITS)}", file=file, field=field
    )


# ------------------------------------------------------------------------------ metadata


def normalize_filter_class(value: Any, *, file: Path | str, field: str) -> str | None:
    """``"CFC60"`` .. ``"CFC1000"`` from 60, "CFC 60", "60" or the ISO letter; None if
    ``unfiltered``/``none``/``unknown``/``0``/null."""
    if value is None:
        return None
    text = str(value).strip().upper().replace(" ", "")
    if text in ("", "NONE", "UNKNOWN", "UNFILTERED", "0", "NOVALUE"):
        return None
    if text in isomme.FILTER_LETTER_CFC:
        return f"CFC{isomme.FILTER_LETTER_CFC[text]}"
    number = text.removeprefix("CFC")
    if number.isdigit() and int(number) in isomme.CFC_FILTER_LETTER:
        return f"CFC{int(number)}"
    raise MeasuredDataError(
        f"expected a filter class CFC60, CFC180, CFC600, CFC1000 (or A-D, unfiltered), "
        f"got {short_repr(value)}",
        file=file,
        field=field,
    )


def _quantity(value: Any, unit: str, *, file: Path, field: str, allow_zero: bool = True) -> float:
    if (
        allow_zero
        and isinstance(value, (int, float))
        and not isinstance(value, bool)
        and (value == 0)
    ):
        return 0.0
    try:
        return parse_quantity(value, unit, file=file, field=field)
    except ScenarioError as exc:
        raise MeasuredDataError(exc.detail, file=file, field=field) from None


def _mapping(value: Any, *, file: Path, field: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise MeasuredDataError(
            f"expected a mapping, got {short_repr(value)}", file=file, field=field
        )
    return dict(value)


def _check_keys(spec: Mapping[str, Any], allowed: Iterable[str], file: Path, field: str) -> None:
    """MeasuredDataError naming the keys of ``spec`` that are not ``allowed``."""
    unknown = set(spec) - set(allowed)
    if unknown:
        raise MeasuredDataError(
            f"unknown keys {sorted(unknown)}; expected {', '.join(sorted(allowed))}",
            file=file,
            field=field,
        )


def _time_zero(raw: Any, file: Path) -> dict:
    spec = _mapping(raw, file=file, field="time_zero")
    _check_keys(spec, ("mode", "offset", "search_window"), file, "time_zero")
    mode = spec.get("mode", "first_contact")
    if mode not in TIME_ZERO_MODES:
        raise MeasuredDataError(
            f"expected one of {', '.join(TIME_ZERO_MODES)}, got {short_repr(mode)}",
            file=file,
            field="time_zero.mode",
        )
    offset = _quantity(spec.get("offset", 0), "s", file=file, field="time_zero.offset")
    window = _quantity(
        spec.get("search_window", 0), "s", file=file, field="time_zero.search_window"
    )
    if window < 0 or (mode == "search" and window <= 0):
        raise MeasuredDataError(
            "expected a positive time (e.g. '20 ms') for mode 'search'",
            file=file,
            field="time_zero.search_window",
        )
    if window > MAX_SEARCH_WINDOW:
        raise MeasuredDataError(
            f"at most {MAX_SEARCH_WINDOW:g} s, got {window:g} s: a crash is over within a "
            "second, so a larger shift means time zero is wrong; state time_zero.offset",
            file=file,
            field="time_zero.search_window",
        )
    if abs(offset) > MAX_OFFSET:
        raise MeasuredDataError(
            f"at most {MAX_OFFSET:g} s either way, got {offset:g} s",
            file=file,
            field="time_zero.offset",
        )
    return {"mode": mode, "offset": offset, "search_window": window}


def _csv_options(raw: Mapping[str, Any], file: Path, field: str) -> csvcurves.CsvOptions:
    names = {f.name for f in fields(csvcurves.CsvOptions)}
    _check_keys(raw, names, file, field)
    opts = dict(raw)
    if not isinstance(opts.get("skip_rows", 0), int) or opts.get("skip_rows", 0) < 0:
        raise MeasuredDataError(
            f"expected a non-negative integer, got {short_repr(opts.get('skip_rows'))}",
            file=file,
            field=f"{field}.skip_rows",
        )
    if "decimal" in opts:
        opts["decimal"] = str(opts["decimal"])
    if "unit_row" in opts and not isinstance(opts["unit_row"], bool):
        raise MeasuredDataError(
            f"expected true or false, got {short_repr(opts['unit_row'])}",
            file=file,
            field=f"{field}.unit_row",
        )
    return csvcurves.CsvOptions(**opts)


def read_metadata(path: Path) -> dict:
    """The parsed ``test.yaml`` mapping. Raises MeasuredDataError if missing or not YAML."""
    try:
        data = read_yaml_file(path, encoding="utf-8-sig")
    except FileNotFoundError:
        raise MeasuredDataError(
            f"no metadata file: a test folder needs a '{METADATA_FILE}'", file=path
        ) from None
    except OSError as exc:
        raise MeasuredDataError(
            f"cannot read the metadata file: {exc.strerror or exc}", file=path
        ) from None
    except YamlProblem as exc:
        raise MeasuredDataError(str(exc), file=path) from None
    if data is None:
        raise MeasuredDataError("the metadata file is empty", file=path)
    if not isinstance(data, Mapping):
        raise MeasuredDataError("expected a mapping of keys (name, channels, ...)", file=path)
    return dict(data)


# ------------------------------------------------------------------------------ curves


def check_curve(time: np.ndarray, values: np.ndarray, *, file: Path | str, field: str) -> None:
    """Equal lengths, at least two samples, finite samples, strictly increasing time.

    Raises:
        MeasuredDataError: naming the first offending sample (1-based) and its time.
    """
    if time.size != values.size:
        raise MeasuredDataError(
            f"{time.size} time values but {values.size} data values", file=file, field=field
        )
    if time.size < 2:
        raise MeasuredDataError(
            f"a curve needs at least two samples, got {time.size}", file=file, field=field
        )
    bad_t = ~np.isfinite(time)
    if bad_t.any():
        i = int(np.flatnonzero(bad_t)[0])
        raise MeasuredDataError(
            f"time of sample {i + 1} is {time[i]} (NaN or missing)", file=file, field=field
        )
    bad_v = ~np.isfinite(values)
    if bad_v.any():
        i = int(np.flatnonzero(bad_v)[0])
        raise MeasuredDataError(
            f"value of sample {i + 1} (t = {time[i]:.6g} s) is {values[i]} (NaN, missing or "
            f"infinite); {int(bad_v.sum())} such samples",
            file=file,
            field=field,
        )
    steps = np.diff(time)
    if (steps <= 0).any():
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise MeasuredDataError(
            f"time is not strictly increasing at sample {i + 1}: {time[i]:.9g} s after "
            f"{time[i - 1]:.9g} s",
            file=file,
            field=field,
        )


def check_sample_rate(time: np.ndarray, stated: float, *, file: Path | str, field: str) -> None:
    """The data's rate (1 / median step) within 1 % of ``stated`` [Hz]."""
    actual = 1.0 / float(np.median(np.diff(time)))
    if abs(actual - stated) > SAMPLE_RATE_RTOL * stated:
        raise MeasuredDataError(
            f"sample rate {stated:g} Hz stated, but the data are sampled at {actual:.6g} Hz",
            file=file,
            field=field,
        )


def _format_of(spec: Mapping[str, Any], path: Path, meta_file: Path, field: str) -> str:
    fmt = spec.get("format")
    if fmt is not None:
        if fmt not in ("csv", "isomme"):
            raise MeasuredDataError(
                f"expected 'csv' or 'isomme', got {short_repr(fmt)}",
                file=meta_file,
                field=f"{field}.format",
            )
        return fmt
    if path.is_dir() or path.suffix.lower() == ".mme":
        return "isomme"
    if path.suffix.lower() in CSV_SUFFIXES:
        return "csv"
    raise MeasuredDataError(
        f"cannot tell the format of '{spec.get('file')}' (CSV: {', '.join(CSV_SUFFIXES)}; "
        "ISO-MME: a .mme file or its folder); add format: csv or format: isomme",
        file=meta_file,
        field=f"{field}.file",
    )


class _Reader:
    """Reads each curve file once per test."""

    def __init__(self, meta_file: Path):
        self.meta_file = meta_file
        self.tables: dict[tuple[Path, csvcurves.CsvOptions], Any] = {}
        self.tests: dict[Path, isomme.IsoMmeTest] = {}
        self.codes: dict[Path, set[str]] = {}

    def csv_curve(
        self, path: Path, spec: Mapping[str, Any], options: csvcurves.CsvOptions, field: str
    ) -> tuple[np.ndarray, np.ndarray]:
        key = (path, options)
        if key not in self.tables:
            self.tables[key] = csvcurves.read_csv_table(path, options)
        frame = self.tables[key]
        if "column" not in spec:
            raise MeasuredDataError(
                "a CSV channel needs 'column' (header name or 0-based index)",
                file=self.meta_file,
                field=f"{field}.column",
            )
        column, time_column = spec["column"], spec.get("time_column", 0)
        values = csvcurves.column_values(
            frame, column, path=path, field=f"column {short_repr(column)}", decimal=options.decimal
        )
        time = csvcurves.column_values(
            frame,
            time_column,
            path=path,
            field=f"time column {short_repr(time_column)}",
            decimal=options.decimal,
        )
        return time, values

    def isomme_channel(self, path: Path, code: str, codes: set[str]) -> isomme.IsoMmeChannel:
        mme = isomme.find_mme(path).resolve()
        # one test may be named as its folder by one channel and as its .mme by another:
        # re-read with the union of the codes when a new one is asked for
        wanted = self.codes.get(mme, set()) | codes | {code}
        if mme not in self.tests or wanted != self.codes[mme]:
            self.tests[mme] = isomme.read_isomme(mme, wanted)
            self.codes[mme] = wanted
        return self.tests[mme].channel(code)


def _channel(
    quantity: str,
    spec: Mapping[str, Any],
    *,
    folder: Path,
    meta_file: Path,
    reader: _Reader,
    csv_defaults: Mapping[str, Any],
    default_filter: str | None,
    default_rate: float | None,
    isomme_codes: Mapping[Path, set[str]],
) -> Channel:
    field = f"channels.{quantity}"
    _check_keys(spec, CHANNEL_KEYS, meta_file, field)
    if not spec.get("file"):
        raise MeasuredDataError(
            "missing 'file' (the curve file, relative to test.yaml)",
            file=meta_file,
            field=f"{field}.file",
        )
    path = (folder / str(spec["file"])).resolve()
    fmt = _format_of(spec, path, meta_file, field)
    scale = spec.get("scale", 1.0)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale):
        raise MeasuredDataError(
            f"expected a number, got {short_repr(scale)}", file=meta_file, field=f"{field}.scale"
        )
    sign = spec.get("sign", 1)
    if sign not in (1, -1) or isinstance(sign, bool):
        raise MeasuredDataError(
            f"expected 1 or -1, got {short_repr(sign)}", file=meta_file, field=f"{field}.sign"
        )
    filter_class = normalize_filter_class(
        spec.get("filter_class", default_filter), file=meta_file, field=f"{field}.filter_class"
    )
    code = None
    if fmt == "csv":
        if not path.is_file():
            raise MeasuredDataError("curve file not found", file=path, field=f"{field}.file")
        options = _csv_options(
            {**csv_defaults, **_mapping(spec.get("csv"), file=meta_file, field=f"{field}.csv")},
            meta_file,
            f"{field}.csv",
        )
        time, raw = reader.csv_curve(path, spec, options, field)
        unit = spec.get("unit")
        unit_field, unit_file, source = f"{field}.unit", meta_file, str(path)
        time_unit, time_file = spec.get("time_unit", "s"), meta_file
    else:
        if "code" not in spec:
            raise MeasuredDataError(
                "an ISO-MME channel needs 'code' (its channel code)",
                file=meta_file,
                field=f"{field}.code",
            )
        code = str(spec["code"]).strip()
        ch = reader.isomme_channel(path, code, isomme_codes[path])
        assert ch.file is not None
        source = str(ch.file)
        if ch.time is None:
            raise MeasuredDataError(
                "the channel has no time axis (no 'Sampling interval', "
                "no explicit reference channel)",
                file=ch.file,
                field="Sampling interval",
            )
        time, raw = ch.time, ch.values
        unit = spec.get("unit", ch.unit)
        unit_field, unit_file = (
            (f"{field}.unit", meta_file) if "unit" in spec else ("Unit", ch.file)
        )
        time_unit, time_file = spec.get("time_unit", "s"), meta_file
        code = ch.code
        if filter_class is None and "filter_class" not in spec:
            filter_class = ch.filter_class
    factor, si_unit = to_si(unit, quantity, file=unit_file, field=unit_field)
    time_factor = si_factor(time_unit, "s", file=time_file, field=f"{field}.time_unit")
    lo, hi = TIME_UNIT_RANGE
    if not lo <= time_factor <= hi:
        raise MeasuredDataError(
            f"a time unit of {time_factor:g} s is outside {lo:g} s to {hi:g} s; "
            "expected a unit such as s or ms",
            file=time_file,
            field=f"{field}.time_unit",
        )
    with np.errstate(over="ignore", invalid="ignore"):
        time = np.asarray(time, dtype=float) * time_factor
        values = sign * scale * factor * np.asarray(raw, dtype=float)
    check_curve(time, values, file=source, field=quantity)
    if time.size > 1 and float(np.min(np.diff(time))) < MIN_SAMPLE_INTERVAL:
        raise MeasuredDataError(
            f"samples {float(np.min(np.diff(time))):.3g} s apart (more than 100 MHz); "
            "is the time unit right?",
            file=time_file,
            field=f"{field}.time_unit",
        )
    big = np.abs(values) > MAX_ABS_VALUE
    if big.any():
        i = int(np.flatnonzero(big)[0])
        raise MeasuredDataError(
            f"value of sample {i + 1} is {values[i]:.3g} {si_unit}, beyond any crash "
            f"measurement (|value| <= {MAX_ABS_VALUE:g} {si_unit}); is the unit or scale right?",
            file=source,
            field=quantity,
        )
    rate = spec.get("sample_rate")
    if rate is not None:
        check_sample_rate(
            time,
            _quantity(rate, "Hz", file=meta_file, field=f"{field}.sample_rate", allow_zero=False),
            file=source,
            field=f"{field}.sample_rate",
        )
    elif default_rate is not None:
        check_sample_rate(time, default_rate, file=source, field="sample_rate")
    return Channel(quantity, time, values, si_unit, str(unit), code, filter_class, source)


# ------------------------------------------------------------------------------ public


def metadata_path(folder: str | os.PathLike[str]) -> Path:
    """``folder/test.yaml`` (or ``folder`` itself if it is the metadata file)."""
    p = Path(folder)
    if p.is_file() or p.suffix.lower() in (".yaml", ".yml"):
        return p
    if not p.exists():
        raise MeasuredDataError("no such test folder", file=p)
    return p / METADATA_FILE


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


def _check_text(value: Any, file: Path, field: str) -> None:
    """A name, source or path with NUL or another control character is refused."""
    if isinstance(value, str) and _CONTROL.search(value):
        raise MeasuredDataError(
            "contains a control character (NUL, escape, ...); expected plain text",
            file=file,
            field=field,
        )


def test_name(folder: str | os.PathLike[str]) -> str:
    """The test's ``name`` (default: its folder's name), read from the metadata alone."""
    meta_file = metadata_path(folder).absolute()
    name = read_metadata(meta_file).get("name", meta_file.parent.name)
    if not isinstance(name, str) or not name.strip():
        raise MeasuredDataError(
            f"expected text, got {short_repr(name)}", file=meta_file, field="name"
        )
    return name


def load_test(folder: str | os.PathLike[str]) -> MeasuredTest:
    """Read a test folder (or its ``test.yaml``): metadata checked, curves in SI.

    Raises:
        MeasuredDataError: missing metadata or curve file, missing channel/column/code,
            unknown or wrong-dimension unit, non-monotonic time, NaN, empty file, unequal
            lengths, sample-rate mismatch -- always naming the file and the field.
    """
    meta_file = metadata_path(folder).absolute()
    data = read_metadata(meta_file)
    base = meta_file.parent
    name = data.pop("name", base.name)
    source = data.pop("source", "not stated")
    scenario_raw = data.pop("scenario", None)
    for key, value in (("name", name), ("source", source), ("scenario", scenario_raw)):
        _check_text(value, meta_file, key)
    scenario = None
    if scenario_raw is not None:
        if not isinstance(scenario_raw, str) or not scenario_raw.strip():
            raise MeasuredDataError(
                f"expected a path to a scenario file, got {short_repr(scenario_raw)}",
                file=meta_file,
                field="scenario",
            )
        scenario = (base / scenario_raw).resolve()
        if not scenario.is_file():
            raise MeasuredDataError(
                f"scenario file not found: {scenario}", file=meta_file, field="scenario"
            )
    time_zero = _time_zero(data.pop("time_zero", None), meta_file)
    video = read_video_spec(data.pop("video", None), base, meta_file)
    overrides = data.pop("overrides", [])
    if not isinstance(overrides, list) or not all(
        isinstance(o, str) and "=" in o for o in overrides
    ):
        raise MeasuredDataError(
            "expected a list of 'key=value' strings", file=meta_file, field="overrides"
        )
    # an override's errors name this file and entry, not "--set"
    overrides = [
        Override(o, f"{meta_file} (overrides[{i}])", f"test {meta_file.name} (overrides)")
        for i, o in enumerate(overrides)
    ]
    rate_raw = data.pop("sample_rate", None)
    default_rate = (
        None
        if rate_raw is None
        else _quantity(rate_raw, "Hz", file=meta_file, field="sample_rate", allow_zero=False)
    )
    default_filter = data.pop("filter_class", None)
    csv_defaults = _mapping(data.pop("csv", None), file=meta_file, field="csv")
    defaults = _mapping(
        data.pop("channel_defaults", None), file=meta_file, field="channel_defaults"
    )
    specs = _mapping(data.pop("channels", None), file=meta_file, field="channels")
    if not specs:
        raise MeasuredDataError(
            "no channels: map at least one crashlab quantity to a curve",
            file=meta_file,
            field="channels",
        )
    merged: dict[str, dict] = {}
    isomme_codes: dict[Path, set[str]] = {}
    for quantity, spec in specs.items():
        spec = {**defaults, **_mapping(spec, file=meta_file, field=f"channels.{quantity}")}
        merged[str(quantity)] = spec
        if "code" in spec and spec.get("file"):
            p = (base / str(spec["file"])).resolve()
            isomme_codes.setdefault(p, set()).add(str(spec["code"]).strip())
    reader = _Reader(meta_file)
    channels = {
        quantity: _channel(
            quantity,
            spec,
            folder=base,
            meta_file=meta_file,
            reader=reader,
            csv_defaults=csv_defaults,
            default_filter=default_filter,
            default_rate=default_rate,
            isomme_codes=isomme_codes,
        )
        for quantity, spec in merged.items()
    }
    return MeasuredTest(
        folder=base,
        name=str(name),
        scenario=scenario,
        source=str(source),
        time_zero=time_zero,
        channels=channels,
        overrides=list(overrides),
        metadata_file=meta_file,
        meta=data,
        video=video,
    )


def find_tests(root: str | os.PathLike[str]) -> list[Path]:
    """Test folders (holding a ``test.yaml``) at or below ``root``, sorted by path.

    Raises:
        MeasuredDataError: ``root`` is not a folder.
    """
    r = Path(root)
    if not r.is_dir():
        raise MeasuredDataError("not a folder of test data", file=r)
    return sorted({p.parent for p in r.rglob(METADATA_FILE) if p.is_file()})


__all__ = [
    "METADATA_FILE",
    "Channel",
    "MeasuredTest",
    "check_curve",
    "check_sample_rate",
    "expected_unit",
    "find_tests",
    "load_test",
    "normalize_filter_class",
    "si_factor",
    "test_name",
    "to_si",
]
