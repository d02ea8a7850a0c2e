"""Warm start of a study's workers: imported once by the local pool's fork server.

Everything a run needs that costs seconds and depends on nothing but the installation is done
here, so that every worker the fork server forks inherits it instead of paying it again: the
compiled Q-learning kernel (:func:`planner._qkernel.compiled_kernel`, when the ``fast`` extra is
installed; about 1.5 s) and the default robot's action set (:func:`planner.actions.action_set`,
about a second; another robot's is derived in the worker, as before). Neither changes a result:
the kernel computes what the reference does, and both are caches.

Nothing else imports this module (``import planner`` never loads numba); a failure here only
leaves the workers cold.
"""

from __future__ import annotations

__all__ = ["warm"]


def warm() -> None:
    """Load the compiled kernel (if it may run here) and the default robot's actions."""
    try:
        from planner.actions import action_set
        from terrainkit.robot import Robot

        action_set(Robot())
    except Exception:  # a cold worker derives them itself
        pass
    try:
        from planner import _qkernel

        if _qkernel.available():
            _qkernel.compiled_kernel()
    except Exception:  # a cold worker loads the kernel itself
        pass


warm()
