"""Baseline policies of the decision environment (``placebench/PlaceDecision-v0``).

:func:`thesis_action` is the thesis's program (the best-ranked pose, the selection's first site,
the placer's own roll order). :class:`PoseBandit` learns which candidate stable pose to place in:
a ridge regression from a pose's features (:func:`~placebench.env.steering.pose_features`,
standardized) to the placing verdict, trained on trials where each candidate was tried (full
information), choosing the pose of highest predicted success (ties: the thesis's rank). It is the
simplest learner that can beat the thesis's rule on the decision the thesis gets wrong most often
(a curved face ranked first: cans that roll).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray


def thesis_action() -> NDArray[np.int64]:
    """The thesis's decision: pose 0, site 0, the placer's roll order."""
    return np.zeros(3, dtype=np.int64)


@dataclass
class PoseBandit:
    """A full-information contextual bandit over the candidate stable poses (ridge regression).

    Attributes:
        ridge: The regularization (in standardized feature units).
        rank_bonus: Predicted success added per rank toward the thesis's first (a prior: ties and
            near-ties go the thesis's way).
        weights: The fitted weights (with the intercept last), None before :meth:`fit`.
    """

    ridge: float = 1.0
    rank_bonus: float = 0.02
    weights: NDArray[np.float64] | None = None
    _mean: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    _scale: NDArray[np.float64] = field(default_factory=lambda: np.ones(0))

    def fit(self, features: NDArray[np.float64], rewards: NDArray[np.float64]) -> PoseBandit:
        """Fits success from pose features.

        Args:
            features: One row per (trial, pose) tried, shape (N, F).
            rewards: The verdicts, shape (N,), 1 placed, 0 not.
        """
        x = np.asarray(features, dtype=float)
        self._mean = x.mean(axis=0)
        self._scale = np.where(x.std(axis=0) > 1e-9, x.std(axis=0), 1.0)
        z = np.column_stack([(x - self._mean) / self._scale, np.ones(len(x))])
        reg = self.ridge * np.eye(z.shape[1])
        reg[-1, -1] = 0.0
        self.weights = np.linalg.solve(z.T @ z + reg, z.T @ np.asarray(rewards, dtype=float))
        return self

    def predict(self, features: NDArray[np.float64]) -> NDArray[np.float64]:
        """Predicted success of each pose, shape (K,)."""
        if self.weights is None:
            raise RuntimeError("fit the bandit first")
        z = (np.asarray(features, dtype=float) - self._mean) / self._scale
        return np.column_stack([z, np.ones(len(z))]) @ self.weights

    def act(self, obs: dict[str, Any]) -> NDArray[np.int64]:
        """The decision for an observation: the best predicted pose, the thesis's site and roll."""
        mask = np.asarray(obs["pose_mask"], dtype=bool)
        if not mask.any():
            return thesis_action()
        score = self.predict(obs["poses"]) - self.rank_bonus * np.arange(len(mask))
        score[~mask] = -np.inf
        return np.array([int(np.argmax(score)), 0, 0], dtype=np.int64)
