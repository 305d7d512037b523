"""Environments of the placing task, on one core (:mod:`placebench.env.episode`).

Gymnasium: ``placebench/Place-v0`` and ``placebench/PlaceDecision-v0``; ``dm_env``:
:class:`~placebench.env.placing_env.PlacingEnv`; demonstrations in robomimic's HDF5 layout:
:mod:`placebench.env.demonstrations`.

Importing this package registers the Gymnasium environments (Gymnasium 1.x loads no plug-in entry
points by itself): ``import placebench.env`` then ``gymnasium.make("placebench/Place-v0")``, or
``gymnasium.make("placebench.env:placebench/Place-v0")`` without the import.
"""

from placebench.env.registration import register_envs

register_envs()
