"""Whether a suite's floor plan can hold the furniture it asks for, checked before a run.

The layout (:func:`placebench.scene.scene_builder.furniture_layout`) draws each piece's place in
the suite's distance and bearing ranges and leaves a piece out when 200 draws find no free spot.
A suite asking for more than fits (``surfaces.count = [40, 40]``, two large tables 1.2-1.5 m away
within 0.4 rad) would silently get fewer pieces than it says. :func:`check_layout_capacity` runs
the layout itself at the suite's largest counts on a few fixed seeds and refuses the suite when
pieces are left out, naming the keys to change.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from placebench.config import ConfigError, SuiteConfig

#: Sample layouts drawn at the largest counts.
SAMPLES = 20
#: Share of sample layouts that may leave a piece out (a rare crowded draw), at most.
TOLERATED = 0.1


def check_layout_capacity(cfg: SuiteConfig, where: str = "") -> None:
    """Refuses a suite whose largest furniture counts do not fit its distance and bearing ranges.

    Args:
        cfg: The suite.
        where: The file (and overrides) it came from, for messages.

    Raises:
        ConfigError: Naming the counts, the ranges and how many pieces fitted.
    """
    from placebench.scene.scene_builder import furniture_layout

    s = cfg.surfaces
    wanted = (s.count[1] if s.kinds else 0) + (s.non_surface_count[1] if s.non_surfaces else 0)
    if wanted == 0:
        return
    worst = replace(
        cfg,
        surfaces=replace(
            s,
            count=(s.count[1], s.count[1]),
            none_probability=0.0,
            non_surface_count=(s.non_surface_count[1], s.non_surface_count[1]),
        ),
    )
    placed = [len(furniture_layout(worst, np.random.default_rng(seed))) for seed in range(SAMPLES)]
    short = sum(n < wanted for n in placed)
    if short > TOLERATED * SAMPLES:
        raise ConfigError(
            f"{where or cfg.name}: surfaces.count up to {s.count[1]} and non_surface_count up to "
            f"{s.non_surface_count[1]} ({wanted} pieces) do not fit within surfaces.distance = "
            f"{list(s.distance)} m and bearing = {list(s.bearing)} rad: in {SAMPLES} sample layouts "
            f"as few as {min(placed)} fitted. Widen the ranges or ask for fewer pieces"
        )
