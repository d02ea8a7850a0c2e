"""The paper's learning schedules and selection rule (eqs. 1-3), shared by the Q-learner's
reference loop (:mod:`planner.qlearning`) and its compiled kernel (:mod:`planner._qkernel`).
"""

from __future__ import annotations

import math

__all__ = ["boltzmann", "learning_rate", "temperature", "weights"]


def learning_rate(alpha0: float, n0: float, n: int) -> float:
    """Eq. (1): ``alpha0 n0 / (n0 + n)`` after ``n`` earlier updates of the pair.

    Examples
    --------
    >>> learning_rate(1.0, 1.0, 0), learning_rate(1.0, 1.0, 3)
    (1.0, 0.25)
    """
    return alpha0 * n0 / (n0 + n)


def temperature(e0: float, e_min: float, beta: float, n: int) -> float:
    """Eq. (3) unrolled: ``E_n = E_min + beta^n (E0 - E_min)``.

    Examples
    --------
    >>> round(temperature(0.9, 0.0, 0.9, 2), 6)
    0.729
    """
    return e_min + beta**n * (e0 - e_min)


def boltzmann(values: list[float], e: float) -> list[float]:
    """Eq. (2): selection probabilities ``exp(Q/E) / sum exp(Q/E)``, computed as
    ``exp((Q - max Q)/E)`` so that nothing overflows; at ``E = 0`` (or when the differences
    underflow) it is greedy with ties shared equally.

    The learner draws from the same weights before the division (:func:`weights`): it picks the
    first action whose cumulative weight exceeds ``u`` times their sum, ``u`` uniform in [0, 1).

    Examples
    --------
    >>> [round(p, 4) for p in boltzmann([0.0, 0.012], 0.9)]
    [0.4967, 0.5033]
    >>> boltzmann([1.0, 3.0, 3.0], 0.0)
    [0.0, 0.5, 0.5]
    >>> boltzmann([1e308, -1e308], 1e-300)
    [1.0, 0.0]
    """
    scores = weights(values, e)
    total = sum(scores)
    return [w / total for w in scores]


def weights(values: list[float], e: float) -> list[float]:
    """The unnormalised weights of :func:`boltzmann` (greedy, ties shared, at ``E = 0``)."""
    top = max(values)
    if e <= 0.0:
        return [1.0 if v == top else 0.0 for v in values]
    exp = math.exp
    return [exp((v - top) / e) for v in values]
