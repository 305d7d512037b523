"""How placebench compiles its hot per-pixel and per-point loops (Numba): the options, said once.

- One explicit signature per kernel (:func:`kernel`), so it is compiled when its module is
  imported, never in the middle of a trial, and a call with other types fails at once (the
  wrappers pass C-contiguous arrays of the signature's types).
- Cached on disk beside the module (``__pycache__``, or where ``NUMBA_CACHE_DIR`` says): the first
  import on a machine compiles (a second or two a module), later ones load (a few tenths). The
  runner's fork server imports the kernels before it forks a trial.
- NumPy's error model: a division by zero gives inf or NaN, as NumPy does, not an exception;
  it is also what lets the loops vectorize (no branch to raise).
- Never ``fastmath``: no reassociation, no fused multiply-add, no assumption that a value is
  finite. A kernel replacing NumPy array expressions does the same IEEE operations in the same
  order at the same precision, so its results are the same bit for bit, and each module's
  tests hold the array expressions it replaced as its specification.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import njit


def kernel(signature: Any) -> Callable[[Callable[..., Any]], Any]:
    """Decorator: compiles a function for ``signature`` (a Numba signature or its string)."""
    return njit(signature, cache=True, error_model="numpy")


def inlined(function: Callable[..., Any]) -> Any:
    """Decorator: a helper compiled into each kernel that calls it (typed by its callers)."""
    return njit(cache=True, error_model="numpy", inline="always")(function)
