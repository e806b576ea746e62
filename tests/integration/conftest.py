"""Fixtures for the physics and integration tests.

Full runs are the expensive part (about 0.5 s of wall time per simulated second), so every
(scenario, overrides) pair is solved once per test session and shared by all modules that ask
for it through the ``crash`` fixture.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest
from crashcases import Run, solve_case


@pytest.fixture(scope="session")
def crash() -> Callable[..., Run]:
    """``crash("rear_33kmh", "collision.duration=0.4 s", ...)``: a cached solved run."""
    cache: dict[tuple[str, tuple[str, ...]], Run] = {}

    def get(scenario: str, *overrides: str) -> Run:
        key = (scenario, tuple(overrides))
        if key not in cache:
            cache[key] = solve_case(scenario, key[1])
        return cache[key]

    return get
