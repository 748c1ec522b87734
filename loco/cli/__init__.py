"""Subcommands of ``mp-ompl`` that run planner, controllers and simulator together."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from loco.robots.bundle import RobotBundle


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--robot NAME`` (default ``a1``): the robot bundle the subcommand builds,
    one of the ``mp_ompl.robots`` entry points (:mod:`loco.robots.registry`)."""
    parser.add_argument(
        "--robot",
        default="a1",
        metavar="NAME",
        help="the robot: an installed robot bundle (mp_ompl.robots entry point; default a1)",
    )


def robot_of(args: argparse.Namespace) -> RobotBundle:
    """The bundle ``--robot`` names.

    Raises:
        UnknownNameError: not an installed robot (the message lists them).
    """
    from loco.robots import robot_bundle

    return robot_bundle(args.robot)
