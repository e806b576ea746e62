"""The SQLite store: rows round-trip bit for bit, survive a reopen, and resume by status."""

from __future__ import annotations

import math
import struct
from pathlib import Path

from crashlab.study.store import FORMAT, Store


def row(rid: str, idx: int, status: str, value: float) -> dict:
    return {
        "run_id": rid,
        "index": idx,
        "status": status,
        "overrides": ("a=1 N",),
        "summary": {"peak": value, "t": math.nan},
        "units": {"peak": "N"},
        "error": None if status == "ok" else "boom",
        "wall_time": 0.5,
        "model_time": 0.4,
        "worker": "w",
        "histories_file": None,
    }


def bits(x: float) -> bytes:
    return struct.pack("<d", x)


def test_round_trip_and_reopen(tmp_path: Path) -> None:
    value = 0.1 + 0.2  # not a short decimal: must come back with every bit
    with Store(tmp_path / "s.sqlite") as store:
        store.put(row("r1", 1, "ok", value))
        store.put(row("r0", 0, "failed", 1.0))
        store.put(row("r2", 2, "error", 2.0))
    with Store(tmp_path / "s.sqlite") as store:
        rows = list(store.rows())
        assert [r["run_id"] for r in rows] == ["r0", "r1", "r2"]  # design order
        assert bits(rows[1]["summary"]["peak"]) == bits(value)
        assert math.isnan(rows[1]["summary"]["t"])
        assert rows[1]["overrides"] == ("a=1 N",)
        assert store.finished() == {"r0", "r1"}  # error is not final: retried on resume
        assert store.finished(("ok",)) == {"r1"}
        store.put(row("r2", 2, "ok", 3.0))  # a retried run replaces its row
        assert len(list(store.rows())) == 3
        store.set_meta("k", {"x": 1})
        assert store.get_meta("k") == {"x": 1}
        assert store.count() == 3
        assert store.get_meta("format") == FORMAT  # marks the store as crashlab's


def test_wal_mode(tmp_path: Path) -> None:
    with Store(tmp_path / "s.sqlite") as store:
        mode = store._db.execute("PRAGMA journal_mode").fetchone()[0]
    assert mode == "wal"
