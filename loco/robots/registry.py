"""Robot bundles by name, through the entry-point group ``mp_ompl.robots``.

A distribution declares its robots in its metadata (``pyproject.toml``)::

    [project.entry-points."mp_ompl.robots"]
    a1 = "loco.robots.a1:A1"

so a robot can live in its own distribution. The entry point is the one mechanism: a
robot whose entry point is not installed (stale metadata of an editable install) is
unknown until the distribution is reinstalled.
"""

from __future__ import annotations

import importlib.metadata

from loco.robots.bundle import RobotBundle
from mp_ompl.errors import OutOfRangeError, UnknownNameError

ENTRY_POINT_GROUP = "mp_ompl.robots"
#: The robot the commands build when none is named.
DEFAULT_ROBOT = "a1"
#: What the unknown-name error adds: where the names come from.
REINSTALL_HINT = (
    f"robots are the {ENTRY_POINT_GROUP!r} entry points of the installed distributions; "
    "after adding one, reinstall its distribution (pip install -e .)"
)


def robot_names() -> tuple[str, ...]:
    """The names of every installed robot bundle, sorted."""
    return tuple(sorted({p.name for p in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}))


def robot_bundle(name: str) -> RobotBundle:
    """The installed robot bundle called ``name``.

    Raises:
        UnknownNameError: no entry point of that name (the message lists the known ones
            and says to reinstall).
        OutOfRangeError: the entry point does not load a :class:`RobotBundle` named
            ``name``.
    """
    points = {p.name: p for p in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}
    if name not in points:
        raise UnknownNameError("robot", name, sorted(points), hint=REINSTALL_HINT)
    bundle = points[name].load()
    if not isinstance(bundle, RobotBundle) or bundle.name != name:
        raise OutOfRangeError(
            f"entry point {ENTRY_POINT_GROUP}:{name}", points[name].value, f"a RobotBundle {name!r}"
        )
    return bundle


def default_bundle() -> RobotBundle:
    """The bundle of :data:`DEFAULT_ROBOT`, found through its entry point."""
    return robot_bundle(DEFAULT_ROBOT)


def resolve_bundle(robot: RobotBundle | str | None) -> RobotBundle:
    """``robot`` as a bundle: a bundle as it is, a name through :func:`robot_bundle`, and
    None (a caller that names no robot) the A1's bundle, :data:`loco.robots.a1.A1`.

    Raises:
        UnknownNameError: an unknown name.
    """
    if isinstance(robot, RobotBundle):
        return robot
    if robot is None:
        from loco.robots.a1 import A1

        return A1
    return robot_bundle(str(robot))
