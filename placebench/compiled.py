"""How placebench compiles its hot per-pixel and per-point loops (Numba): the options, said once.

- One explicit signature per kernel (:func:`kernel`), so it is compiled when its module is
  imported, never in the middle of a trial, and a call with other types fails at once (the
  wrappers pass C-contiguous arrays of the signature's types).
- Cached on disk beside the module (``__pycache__``, or where ``NUMBA_CACHE_DIR`` says, else the
  user's cache directory): the first import on a machine compiles (a second or two a module),
  later ones load (a few tenths). The runner's fork server imports the kernels before it forks a
  trial. Where no such place is writable (a read-only install run by a user without a writable
  home), Numba refuses to cache; the kernels are then compiled at every import, with one
  warning, instead of failing the import.
- NumPy's error model: a division by zero gives inf or NaN, as NumPy does, not an exception;
  it is also what lets the loops vectorize (no branch to raise).
- Never ``fastmath``: no reassociation, no fused multiply-add, no assumption that a value is
  finite. A kernel replacing NumPy array expressions does the same IEEE operations in the same
  order at the same precision, so its results are the same bit for bit, and each module's
  tests hold the array expressions it replaced as its specification.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

from numba import njit

logger = logging.getLogger(__name__)

#: What Numba's error says where it has no writable place for a function's cache.
_NO_CACHE = "cannot cache function"


def _compiled(function: Callable[..., Any], jit: Callable[[bool], Any]) -> Any:
    """``jit(cache)(function)``: cached on disk where Numba can write a cache, else uncached."""
    try:
        return jit(True)(function)
    except RuntimeError as error:
        if _NO_CACHE not in str(error):
            raise
        logger.warning("%s; compiling %s without a disk cache", error, function.__qualname__)
        return jit(False)(function)


def kernel(signature: Any) -> Callable[[Callable[..., Any]], Any]:
    """Decorator: compiles a function for ``signature`` (a Numba signature or its string)."""

    def jit(cache: bool) -> Any:
        return njit(signature, cache=cache, error_model="numpy")

    return lambda function: _compiled(function, jit)


def inlined(function: Callable[..., Any]) -> Any:
    """Decorator: a helper compiled into each kernel that calls it (typed by its callers)."""
    return _compiled(function, lambda cache: njit(cache=cache, error_model="numpy", inline="always"))
