"""Fuzzing the command line with hostile scenario, test-data and study files.

A seeded generator mutates the shipped files (a value replaced by a hostile one, a key
renamed or dropped, duplicate keys, alias bombs, deep nesting, truncation, binary bytes,
UTF-16, NUL bytes, a file over the size limit...). Each case is first given to the library:
if it loads (the mutation happened to be valid input) it is counted as accepted and not run.
Otherwise the CLI must, for that case:

* exit 2 with exactly one line, ``Error: ...``, naming one of the case's files;
* print no traceback;
* write and delete nothing outside a fresh output folder (the case folder, which is also the
  working directory, is compared before and after);
* finish within CASE_SECONDS.

Every case runs in-process (typer's CliRunner); a few are repeated as real subprocesses.
"""

from __future__ import annotations

import copy
import os
import random
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from crashlab.cli import app
from crashlab.errors import CrashlabError

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
STUDY = ROOT / "studies" / "headrest_design.yaml"
SEED = 20261215
CASES = {"scenario": 150, "test": 80, "study": 70}
# A case is a load that fails on bad input: 0.1-0.3 s measured; 5 s is a hang, not jitter.
CASE_SECONDS = 5.0

HOSTILE: list[Any] = [
    "",
    "1e400 m",
    "9**9**9",
    "(9)**9**9 N",
    "1" * 5000,
    "-1",
    "-1 kg",
    "nan",
    "inf m/s",
    "1e-30 kg",
    "1e6 km/h",
    "1e-300 s",
    "1 ns",
    "1 GHz",
    "10 furlongs",
    "1 N*m",
    "0 s",
    "a\x00b",
    "\x1b[31mred",
    "../../../etc/passwd",
    [],
    {},
    {"value": {}},
    {"value": "3 m", "source": ["x"]},
    ["x"] * 3,
    True,
    None,
    1e308,
    10**40,
    -0.0,
]
BOMB = "bomb_a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"bomb_{c}: &{c} [{', '.join(['*' + p] * 9)}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)


@dataclass
class Case:
    """Files to write (relative path -> bytes), the CLI arguments, and a library check."""

    kind: str
    what: str
    files: dict[str, bytes]
    args: list[str]
    names: tuple[str, ...]  # file names an error may name
    check: Callable[[Path], None] = field(repr=False, default=lambda folder: None)


# ------------------------------------------------------------------------------ mutations


def _paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path into nested dicts and lists."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append((*prefix, k))
            out.extend(_paths(v, (*prefix, k)))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.append((*prefix, i))
            out.extend(_paths(v, (*prefix, i)))
    return out


def _parent(data: Any, path: tuple) -> Any:
    for key in path[:-1]:
        data = data[key]
    return data


def mutate_data(rng: random.Random, data: Any) -> tuple[Any, str]:
    """One structural mutation of parsed YAML: replace, rename, drop or add a key."""
    data = copy.deepcopy(data)
    paths = _paths(data)
    path = rng.choice(paths)
    parent, last = _parent(data, path), path[-1]
    op = rng.choice(["replace", "replace", "replace", "rename", "drop", "add", "top"])
    if op == "replace":
        value = rng.choice(HOSTILE)
        parent[last] = value
        return data, f"replace {'.'.join(map(str, path))} by {str(value)[:30]!r}"
    if op == "rename" and isinstance(last, str):
        parent[last + rng.choice(["x", "_", "s"])] = parent.pop(last)
        return data, f"rename {last}"
    if op == "drop" and isinstance(parent, dict):
        del parent[last]
        return data, f"drop {last}"
    if op == "top":
        return rng.choice([[1, 2], "text", 42]), "top level not a mapping"
    if isinstance(parent, dict):
        parent["unknown_" + str(rng.randrange(1000))] = rng.choice(HOSTILE)
        return data, "add an unknown key"
    parent.append(rng.choice(HOSTILE))
    return data, "append to a list"


def mutate_text(rng: random.Random, text: str) -> tuple[bytes, str]:
    """One textual mutation of a YAML file."""
    op = rng.choice(
        ["duplicate", "bomb", "deep", "truncate", "garbage", "utf16", "nul", "tab", "huge"]
    )
    lines = text.splitlines()
    if op == "duplicate":
        tops = [line for line in lines if line and line[0].isalpha() and ":" in line]
        return (text + "\n" + rng.choice(tops) + "\n").encode(), "duplicate top-level key"
    if op == "bomb":
        return (text + "\n" + BOMB).encode(), "alias bomb"
    if op == "deep":
        depth = rng.choice([100, 5000])
        return (text + "\ndeep: " + "[" * depth + "]" * depth + "\n").encode(), "deep nesting"
    if op == "truncate":
        cut = rng.randrange(1, max(2, len(text)))
        return text[:cut].encode(), f"truncated at {cut}"
    if op == "garbage":
        return bytes(rng.randrange(256) for _ in range(rng.randrange(1, 400))), "random bytes"
    if op == "utf16":
        return text.encode("utf-16"), "UTF-16"
    if op == "nul":
        cut = rng.randrange(len(text))
        return (text[:cut] + "\x00" + text[cut:]).encode(), "NUL byte"
    if op == "tab":
        return text.replace("  ", "\t", 1).encode(), "tab indentation"
    return (text + "#" + "x" * 1_100_000 + "\n").encode(), "file over 1 MB"


def dump(data: Any) -> bytes:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True).encode()


# ------------------------------------------------------------------------------ cases


def _shipped(name: str) -> bytes:
    return (SCENARIOS / name).read_bytes()


def _scenario_case(rng: random.Random) -> Case:
    from crashlab.scenario import load_scenario

    target = rng.choice(["rear_33kmh.yaml", "base.yaml", "sled_euroncap_low_16kmh.yaml"])
    text = _shipped(target).decode()
    if rng.random() < 0.6:
        body, what = mutate_data(rng, yaml.safe_load(text))
        content = dump(body)
    else:
        content, what = mutate_text(rng, text)
    run = "base.yaml" if target == "base.yaml" else target
    files = {"base.yaml": _shipped("base.yaml"), target: content}
    if target.startswith("sled"):
        files["pulses/euroncap_low_16kmh.csv"] = (
            SCENARIOS / "pulses/euroncap_low_16kmh.csv"
        ).read_bytes()
    return Case(
        "scenario",
        f"{target}: {what}",
        files,
        ["run", run, "--out", "out"],
        tuple(files) + tuple(Path(f).name for f in files),
        lambda folder: load_scenario(folder / run),
    )


def _test_files(rng: random.Random) -> tuple[dict[str, Any], bytes]:
    meta = {
        "name": "T",
        "scenario": "../rear_33kmh.yaml",
        "source": "fuzz",
        "time_zero": {"mode": "search", "offset": "0 ms", "search_window": "10 ms"},
        "sample_rate": "10 kHz",
        "filter_class": "CFC1000",
        "overrides": ["collision.duration=0.3 s"],
        "channel_defaults": {"file": "c.csv", "time_column": "t", "time_unit": "ms"},
        "channels": {
            "head_acceleration_x": {"column": "ax", "unit": "g"},
            "vehicle_1_velocity_x": {"column": "v", "unit": "km/h", "sign": -1},
        },
    }
    rows = ["t,ax,v"] + [
        f"{0.1 * i:.1f},{rng.uniform(-5, 5):.4f},{0.01 * i:.3f}" for i in range(400)
    ]
    return meta, ("\n".join(rows) + "\n").encode()


def _test_case(rng: random.Random) -> Case:
    from crashlab.measured import load_test
    from crashlab.scenario import load_scenario
    from crashlab.validation.compare import VALIDATION_STEP, simulation_overrides

    meta, csv = _test_files(rng)
    if rng.random() < 0.25:  # the curve file is what is broken
        choice = rng.choice(["1e300", "nan", "abc", "", "1e309"])
        lines = csv.decode().splitlines()
        i = rng.randrange(1, len(lines))
        cells = lines[i].split(",")
        cells[rng.randrange(3)] = choice
        lines[i] = ",".join(cells)
        csv, what = ("\n".join(lines) + "\n").encode(), f"curve cell {choice!r}"
        content = dump(meta)
    elif rng.random() < 0.7:
        body, what = mutate_data(rng, meta)
        content = dump(body)
    else:
        content, what = mutate_text(rng, dump(meta).decode())
    files = {
        "base.yaml": _shipped("base.yaml"),
        "rear_33kmh.yaml": _shipped("rear_33kmh.yaml"),
        "T/test.yaml": content,
        "T/c.csv": csv,
    }

    def check(folder: Path) -> None:
        test = load_test(folder / "T")
        scenario = test.scenario or folder / "rear_33kmh.yaml"
        load_scenario(scenario, simulation_overrides(1e4, VALIDATION_STEP) + test.overrides)

    return Case(
        "test",
        f"test.yaml: {what}",
        files,
        ["validate", "--data", "T", "--out", "out"],
        ("test.yaml", "c.csv", "rear_33kmh.yaml", "base.yaml"),
        check,
    )


def _study_case(rng: random.Random) -> Case:
    from crashlab.scenario import load_scenario
    from crashlab.study import load_study

    data = yaml.safe_load(STUDY.read_text())
    data["base"] = "rear_33kmh.yaml"
    if rng.random() < 0.65:
        body, what = mutate_data(rng, data)
        content = dump(body)
    else:
        content, what = mutate_text(rng, dump(data).decode())
    files = {
        "base.yaml": _shipped("base.yaml"),
        "rear_33kmh.yaml": _shipped("rear_33kmh.yaml"),
        "study.yaml": content,
    }

    def check(folder: Path) -> None:
        study = load_study(folder / "study.yaml")
        load_scenario(study.base, list(study.fixed))

    return Case(
        "study",
        f"study.yaml: {what}",
        files,
        ["sweep", "study.yaml", "--scheduler", "serial", "--out", "out", "--no-plots"],
        ("study.yaml", "rear_33kmh.yaml", "base.yaml"),
        check,
    )


def generate(seed: int = SEED) -> list[Case]:
    rng = random.Random(seed)
    makers = {"scenario": _scenario_case, "test": _test_case, "study": _study_case}
    return [makers[kind](rng) for kind, n in CASES.items() for _ in range(n)]


# ------------------------------------------------------------------------------ running


def _write(folder: Path, files: dict[str, bytes]) -> None:
    for name, content in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content)


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file and folder under ``folder`` except ``out/``: (size, mtime)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        rel = Path(dirpath).relative_to(folder)
        if rel.parts[:1] == ("out",):
            continue
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            if rel == Path(".") and name == "out":
                continue
            st = p.lstat()
            out[str(p.relative_to(folder))] = (st.st_size, st.st_mtime_ns)
    return out


def _problems(case: Case, exit_code: int, output: str, elapsed: float) -> list[str]:
    lines = [line for line in output.splitlines() if line.strip()]
    found = []
    if exit_code != 2:
        found.append(f"exit {exit_code}")
    if "Traceback" in output:
        found.append("traceback")
    if len(lines) != 1 or not lines[0].startswith("Error: "):
        found.append(f"{len(lines)} lines, not one Error: line")
    elif not any(name in lines[0] for name in case.names):
        found.append("the error names none of the case's files")
    if elapsed > CASE_SECONDS:
        found.append(f"took {elapsed:.1f} s")
    return found


def test_fuzz_hostile_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cases = generate()
    runner = CliRunner()
    accepted, clean, failures = 0, 0, []
    start = time.perf_counter()
    for i, case in enumerate(cases):
        folder = tmp_path / f"case{i:03d}"
        folder.mkdir()
        _write(folder, case.files)
        monkeypatch.chdir(folder)
        try:
            case.check(folder)
        except CrashlabError:
            pass
        except Exception as exc:  # a bug: the library must raise its own error types
            failures.append(f"{case.kind} {case.what}: library raised {type(exc).__name__}")
            continue
        else:
            accepted += 1  # valid after all: not simulated (that is the other tests' job)
            continue
        before = _snapshot(folder)
        t0 = time.perf_counter()
        result = runner.invoke(app, case.args)
        elapsed = time.perf_counter() - t0
        problems = _problems(case, result.exit_code, result.output, elapsed)
        if not isinstance(result.exception, (SystemExit, type(None))):
            problems.append(f"raised {type(result.exception).__name__}")
        if _snapshot(folder) != before:
            problems.append("files outside the output folder changed")
        if problems:
            first = result.output.strip().splitlines()[:1]
            failures.append(f"{case.kind} {case.what}: {', '.join(problems)} {first}")
        else:
            clean += 1
    total = time.perf_counter() - start
    rejected = len(cases) - accepted
    print(
        f"\nfuzz: {len(cases)} cases in {total:.1f} s: {rejected} rejected, {clean} of them "
        f"clean; {accepted} accepted as valid input"
    )
    assert not failures, "\n".join(failures[:20])
    # the generator must mostly produce bad input, or the test tests little
    assert rejected >= 0.7 * len(cases)


def test_fuzz_cases_as_real_processes(tmp_path: Path) -> None:
    """Two rejected cases (a scenario and a test) through ``python -m crashlab``: the
    interpreter's own output (exit status, stderr) is what a shell script sees. Two, as each
    process costs 2-7 s of imports on the shared machine."""
    rng = random.Random(SEED + 1)  # other cases than the in-process test's
    picked = [
        c
        for c in generate(SEED + 1)
        if c.what.endswith(("alias bomb", "deep nesting", "NUL byte", "UTF-16"))
    ]
    rng.shuffle(picked)
    kinds: dict[str, Case] = {}
    for case in picked:
        kinds.setdefault(case.kind, case)
    kinds.pop("study", None)
    assert set(kinds) == {"scenario", "test"}
    for i, case in enumerate(kinds.values()):
        folder = tmp_path / f"p{i}"
        folder.mkdir()
        _write(folder, case.files)
        before = _snapshot(folder)
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "crashlab", *case.args],
            cwd=folder,
            capture_output=True,
            text=True,
            timeout=60,
            env={k: v for k, v in os.environ.items() if k != "CRASHLAB_DEBUG"},
        )
        elapsed = time.perf_counter() - t0
        # the process also imports crashlab (about 1-2 s): the limit is for a hang
        problems = _problems(case, proc.returncode, proc.stdout + proc.stderr, elapsed - 3.0)
        assert proc.stdout == "", case.what
        assert not problems, f"{case.what}: {problems}: {proc.stderr[:300]}"
        assert _snapshot(folder) == before
        shutil.rmtree(folder)
