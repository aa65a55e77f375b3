"""The suite's two tiers: the quick one (``make test``, every test not marked ``slow``) and the
full one (``make test-all``, every test). The marker is registered in pyproject.toml."""

from __future__ import annotations

from collections.abc import Iterable

import pytest
from _pytest.mark.structures import ParameterSet

slow = pytest.mark.slow


def quick_first(cases: Iterable[object], quick: int = 1) -> list[ParameterSet]:
    """The cases of a parametrised test, all but the first ``quick`` of them in the slow tier:
    the quick tier checks a fault class on one case, the full suite on every case.

    A case is a ``pytest.param``, a tuple of the test's arguments, or its one argument (wrap
    a single tuple-valued argument in ``pytest.param``)."""
    marked = []
    for k, case in enumerate(cases):
        if not isinstance(case, ParameterSet):
            case = pytest.param(*case) if isinstance(case, tuple) else pytest.param(case)
        if k >= quick:
            case = pytest.param(*case.values, marks=[*case.marks, slow], id=case.id)
        marked.append(case)
    return marked
