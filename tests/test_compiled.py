"""The kernels' compile options: a disk cache where Numba can write one, and none where it cannot."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from numba.core import caching

from placebench.compiled import inlined, kernel


def _twice(x: float) -> float:
    return 2.0 * x


def test_a_kernel_is_cached_where_a_cache_can_be_written() -> None:
    compiled = kernel("float64(float64)")(_twice)
    assert compiled(1.5) == 3.0
    assert compiled._cache._impl.locator is not None


def test_no_writable_cache_compiles_without_one(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    # As on a read-only install run by a user without a writable home: no locator finds a place.
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # _CacheImpl in older Numbas
    monkeypatch.setattr(impl, "_locator_classes", [])
    with caplog.at_level(logging.WARNING, logger="placebench.compiled"):
        compiled = kernel("float64(float64)")(_twice)
        helper = inlined(_twice)
    assert compiled(1.5) == 3.0
    assert helper(np.float64(2.0)) == 4.0
    assert sum("without a disk cache" in r.getMessage() for r in caplog.records) == 2


def test_other_compile_errors_still_raise(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args: object, **kwargs: object) -> object:
        raise RuntimeError("something else")

    monkeypatch.setattr("placebench.compiled.njit", broken)
    with pytest.raises(RuntimeError, match="something else"):
        kernel("float64(float64)")(_twice)
