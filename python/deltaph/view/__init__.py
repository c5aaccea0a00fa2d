"""``deltaph view``: the robot cell in 3-D on one self-contained HTML page.

The scene model (:mod:`deltaph.view.scene`: robots with their joint angles over time, boxes,
belts, moving parts, paths, markers) is filled by :func:`scene_of_trajectory` or
:func:`scene_of_config` and written by :func:`write_html`: a page with every script inline that
opens offline, animates the motion (play/pause, a time slider) and marks the binding limit.
"""

from deltaph.view.build import scene_of_config, scene_of_trajectory, write_html
from deltaph.view.scene import BeltItem, BoxItem, Marker, PartTrack, PathItem, RobotTrack, Scene, Span

__all__ = [
    "BeltItem",
    "BoxItem",
    "Marker",
    "PartTrack",
    "PathItem",
    "RobotTrack",
    "Scene",
    "Span",
    "scene_of_config",
    "scene_of_trajectory",
    "write_html",
]
