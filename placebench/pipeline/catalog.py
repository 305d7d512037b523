"""The catalog of built-in plug-ins: every registry and every built-in, named here once.

Importing a plug-in's module registers nothing; this module lists each built-in by name, the
thesis's first, so that what ``--algo stage=name`` can choose is visible in one place
(``tests/test_registry.py`` checks the list). Third parties add theirs through entry points
(``placebench.<stage>``) or ``module:Class`` (:mod:`placebench.plugins`).
"""

from __future__ import annotations

from typing import Any

from placebench.motion.approach import Approacher, ClosestPointApproach
from placebench.motion.room_approach import RoomApproach
from placebench.motion.rrt import OmplRRTConnect, Planner, RRTConnect
from placebench.perception.multiview import MultiviewModeller, ObjectModeller
from placebench.perception.ransac_surface import RansacFreespaceFinder, RansacSurfaceFinder
from placebench.perception.surface import SurfaceFinder
from placebench.placing.clearance import Clearance
from placebench.placing.handover import HandOver
from placebench.placing.pick_up_tipped import PickUpTipped
from placebench.placing.placer import Placer
from placebench.placing.recover import LeaveIt, Recoverer
from placebench.placing.regrasp import KeepGrasp, Regrasper
from placebench.placing.site_selection import AnyReachable, SiteSelector
from placebench.placing.thesis_placer import ThesisPlacer
from placebench.plugins import Entry, Registry
from placebench.stable_pose.bbox import BoundingBoxStablePose
from placebench.stable_pose.drop_release import DropAsLastResort, DropReleaseStablePose
from placebench.stable_pose.oracle import OracleStablePose
from placebench.stable_pose.quasi_static import QuasiStaticStablePose
from placebench.stable_pose.ransac_plane import RansacPlaneStablePose
from placebench.stable_pose.stable_pose import StablePoseAlgorithm
from placebench.stable_pose.steady import SteadyStablePose
from placebench.stable_pose.thesis import ThesisMarginStablePose, ThesisStablePose
from placebench.stable_pose.tipping import TippingStablePose

#: Every plug-in point in pipeline order: its base class and its built-ins (the thesis's first),
#: as ``(name, class, one line)``.
BUILTINS: dict[str, tuple[type, tuple[tuple[str, type, str], ...]]] = {
    "model_object": (
        ObjectModeller,
        (("multiview", MultiviewModeller, "the thesis's 9-view scan (4 lateral, 1 top, 4 from below)"),),
    ),
    "stable_pose": (
        StablePoseAlgorithm,
        (
            ("thesis", ThesisStablePose, "the thesis's flat patches, largest feasible first (Alg. 2-7)"),
            (
                "thesis-margin",
                ThesisMarginStablePose,
                "thesis patches ranked by stability margin (future work)",
            ),
            (
                "thesis-drop",
                DropReleaseStablePose,
                "thesis patches, then faces released as a short drop where the fingers would touch",
            ),
            (
                "thesis-else-drop",
                DropAsLastResort,
                "thesis patches; only where there are none, faces released as a short drop",
            ),
            (
                "thesis-steady",
                SteadyStablePose,
                "thesis patches, largest first, those that would roll (tipping barrier < 1 mm) last",
            ),
            (
                "tipping",
                TippingStablePose,
                "thesis patches ranked by the energy to tip over (tight support: curved sides roll)",
            ),
            ("quasi-static", QuasiStaticStablePose, "trimesh's quasi-static stable poses of the hull"),
            ("ransac-plane", RansacPlaneStablePose, "the largest RANSAC planes of the points (UOP-Net RPF)"),
            ("bbox", BoundingBoxStablePose, "faces of the minimum-volume bounding box, largest first (BBF)"),
            (
                "oracle",
                OracleStablePose,
                "ORACLE: the object's ground-truth stable poses (reads ground truth)",
            ),
        ),
    ),
    "regrasp": (
        Regrasper,
        (
            ("none", KeepGrasp, "the thesis's: place with the grasp given"),
            (
                "handover",
                HandOver,
                "experimental: hand over to the other gripper where the grasp spares no face, rescan",
            ),
        ),
    ),
    "find_surface": (
        SurfaceFinder,
        (
            (
                "ransac",
                RansacSurfaceFinder,
                "the thesis's repeated RANSAC over a head sweep, regions, free space",
            ),
            (
                "ransac-freespace",
                RansacFreespaceFinder,
                "ransac, taking the best surface the footprint fits on",
            ),
        ),
    ),
    "approach": (
        Approacher,
        (
            (
                "closest-point",
                ClosestPointApproach,
                "the thesis's approach to the surface point closest to the robot",
            ),
            (
                "room",
                RoomApproach,
                "drive to where the object's footprint fits (clutter-aware, beyond the thesis)",
            ),
        ),
    ),
    "place": (
        Placer,
        (
            (
                "thesis",
                ThesisPlacer,
                "the thesis's Algorithms 11-12: sites x 10 rolls, IK, plan, descend, release",
            ),
        ),
    ),
    "site": (
        SiteSelector,
        (
            (
                "any-reachable",
                AnyReachable,
                "the thesis's choice: any reachable surface point, no clutter check",
            ),
            ("clearance", Clearance, "footprint fits between clutter, away from edges, most clearance first"),
        ),
    ),
    "planner": (
        Planner,
        (
            ("rrt-connect", RRTConnect, "our bidirectional RRT-Connect with shortcutting (default)"),
            (
                "ompl-rrtconnect",
                OmplRRTConnect,
                "OMPL's RRTConnect (PyPI ompl) with the same validity checker",
            ),
        ),
    ),
    "recover": (
        Recoverer,
        (
            ("none", LeaveIt, "the thesis's: what was set down stays as it is"),
            (
                "pick-up",
                PickUpTipped,
                "look at what was set down; where it tipped, pick it up from above, rescan, place again",
            ),
        ),
    ),
}

#: The registry of every plug-in point, in pipeline order.
REGISTRIES: dict[str, Registry[Any]] = {
    stage: Registry(stage, base, [Entry(name, cls, text) for name, cls, text in entries])
    for stage, (base, entries) in BUILTINS.items()
}
MODEL_OBJECT: Registry[ObjectModeller] = REGISTRIES["model_object"]
STABLE_POSE: Registry[StablePoseAlgorithm] = REGISTRIES["stable_pose"]
REGRASP: Registry[Regrasper] = REGISTRIES["regrasp"]
FIND_SURFACE: Registry[SurfaceFinder] = REGISTRIES["find_surface"]
APPROACH: Registry[Approacher] = REGISTRIES["approach"]
PLACE: Registry[Placer] = REGISTRIES["place"]
SITE: Registry[SiteSelector] = REGISTRIES["site"]
PLANNER: Registry[Planner] = REGISTRIES["planner"]
RECOVER: Registry[Recoverer] = REGISTRIES["recover"]

#: Sub-points of a plug-in point: ``place`` takes a ``site`` selection and a ``planner``.
SUB_POINTS: dict[str, tuple[str, ...]] = {"place": ("site", "planner")}
