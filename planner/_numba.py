"""The one loader of the compiled kernels (numba) and its policy.

Both kernels — the Q-learning cycles (:mod:`planner._qkernel`) and the walking model's expansion
(:mod:`planner._model_kernel`) — are compiled here, the same way: ``numba.njit(cache=True,
nogil=True)``, loaded by one call, ``None`` with one warning where numba is unusable (the pure
Python references then give the same numbers). numba is imported on first use, never by
``import planner``; its cache lies next to the kernels' modules, or in numba's user-wide cache
directory where site-packages is read-only.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

__all__ = ["njit_loaded", "ran"]

#: Whether a kernel has been compiled and loaded in this process (numba then runs already).
_ran = False


def njit_loaded(
    function: Callable[..., int], load: Callable[[Callable[..., int]], None], fallback: str
) -> Callable[..., int] | None:
    """``numba.njit(cache=True, nogil=True)`` of ``function``, compiled (or loaded from numba's
    cache next to its module) by ``load(kernel)``; ``None``, with a warning ending in
    ``fallback``, when numba is installed but unusable — the caller's pure Python gives the same
    numbers. The one way this package's kernels are compiled."""
    global _ran
    try:
        import numba

        kernel = numba.njit(cache=True, nogil=True)(function)
        load(kernel)
    except Exception as error:  # a broken numba install
        warnings.warn(
            f"numba is installed but unusable ({error}); {fallback}", RuntimeWarning, stacklevel=3
        )
        return None
    _ran = True
    return kernel


def ran() -> bool:
    """Whether numba has loaded a kernel in this process: loading one more is then cheap."""
    return _ran
