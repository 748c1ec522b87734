"""Loose, uneven stones: free boxes a few cm high that move when stepped on."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import mujoco
import numpy as np

from mp_ompl.errors import OutOfRangeError
from sim.arenas.base import Arena, add_ground
from sim.model import WORLD_CONAFFINITY, WORLD_CONTYPE

if TYPE_CHECKING:
    from dm_control import mujoco as dm_mujoco


#: Bounds of an explicit :class:`Stone`: half footprint (m), half height (m), and how far
#: its centre may be from the spawn point (m; the floor plane's half size is 10 m).
STONE_HALF_XY_RANGE_M = (0.005, 1.0)
STONE_HALF_Z_RANGE_M = (0.002, 0.1)
STONE_MAX_CENTRE_M = 9.0
#: Colour of explicit stones (the drawn ones draw a shade).
STONE_RGBA = (0.55, 0.52, 0.5, 1.0)


def _floats(field: str, value: object, n: int) -> tuple[float, ...]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise OutOfRangeError(field, value, f"{n} finite numbers") from None
    if arr.shape != (n,) or not np.isfinite(arr).all():
        raise OutOfRangeError(field, value, f"{n} finite numbers")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class Stone:
    """One stone of an explicit layout: a box resting flat on the floor.

    Attributes:
        centre_xy_m: (2,) centre of its footprint in the world xy plane, m.
        half_size_m: (3,) half extents along its own x, y (footprint) and z (height), m;
            its top is at z = 2 · half_size_m[2].
        yaw_rad: rotation of its x axis from the world x axis about z, rad.

    Raises:
        OutOfRangeError: a field of the wrong length, not finite or outside its range.
    """

    centre_xy_m: tuple[float, float]
    half_size_m: tuple[float, float, float]
    yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        centre = _floats("centre_xy_m", self.centre_xy_m, 2)
        half = _floats("half_size_m", self.half_size_m, 3)
        object.__setattr__(self, "centre_xy_m", centre)
        object.__setattr__(self, "half_size_m", half)
        if not math.isfinite(float(self.yaw_rad)):
            raise OutOfRangeError("yaw_rad", self.yaw_rad, "a finite angle in rad")
        object.__setattr__(self, "yaw_rad", float(self.yaw_rad))
        if math.hypot(*centre) > STONE_MAX_CENTRE_M:
            raise OutOfRangeError(
                "centre_xy_m", centre, f"within {STONE_MAX_CENTRE_M} m of the spawn point"
            )
        lo, hi = STONE_HALF_XY_RANGE_M
        if not all(lo <= v <= hi for v in half[:2]):
            raise OutOfRangeError("half_size_m[0:2]", half[:2], f"[{lo}, {hi}] m each")
        lo, hi = STONE_HALF_Z_RANGE_M
        if not lo <= half[2] <= hi:
            raise OutOfRangeError("half_size_m[2]", half[2], f"[{lo}, {hi}] m")

    @property
    def top_m(self) -> float:
        """Height of its top face above the floor, m."""
        return 2.0 * self.half_size_m[2]

    def corners_xy_m(self) -> np.ndarray:
        """Corners (4, 2) of its footprint in the world xy plane, m."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        hx, hy = self.half_size_m[:2]
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return np.asarray(self.centre_xy_m) + local @ np.array([[c, s], [-s, c]])


def _footprints_overlap(a: Stone, b: Stone) -> bool:
    """Whether two footprints (rotated rectangles) overlap (separating-axis test)."""
    ca, cb = a.corners_xy_m(), b.corners_xy_m()
    for yaw in (a.yaw_rad, b.yaw_rad):
        for axis in ((math.cos(yaw), math.sin(yaw)), (-math.sin(yaw), math.cos(yaw))):
            pa, pb = ca @ axis, cb @ axis
            if pa.max() <= pb.min() or pb.max() <= pa.min():
                return False
    return True


def _check_layout(stones: object) -> tuple[Stone, ...]:
    if not isinstance(stones, Sequence) or isinstance(stones, str):
        raise OutOfRangeError("stones", stones, "a sequence of Stone, or None")
    layout = tuple(stones)
    if not 1 <= len(layout) <= 2500:
        raise OutOfRangeError("stones", f"{len(layout)} stones", "1 to 2500 stones")
    for i, stone in enumerate(layout):
        if not isinstance(stone, Stone):
            raise OutOfRangeError(f"stones[{i}]", stone, "a sim.arenas.Stone")
    for i, a in enumerate(layout):
        for j in range(i):
            if _footprints_overlap(a, layout[j]):
                raise OutOfRangeError(
                    f"stones[{i}].centre_xy_m",
                    a.centre_xy_m,
                    f"a footprint clear of stones[{j}]'s (centre {layout[j].centre_xy_m})",
                )
    return layout


@dataclass(frozen=True)
class StonesArena(Arena):
    """Flat floor with a field of loose box stones in front of the spawn point.

    Stones lie on a ``rows x cols`` grid of square cells (cell side ``cell_m``) starting at
    ``x_start_m`` ahead of the spawn point and centred on y = 0, so the robot starts on
    bare floor and walks (+x) onto them. At :meth:`build` every stone draws its half
    extents (footprint ``half_extent_m`` range, height ``half_height_m`` range) from the
    arena's random state; at every episode (:meth:`initialize_episode`) it draws a yaw and
    an offset inside its cell that keeps it from touching its neighbours, and rests flat on
    the floor. Stones are free bodies of density ``density_kgpm3`` (granite is about
    2700 kg/m³), so a foot on an edge tips or slides them.

    Resting stones are allowed to sleep (MuJoCo's island sleeping) so that an untouched
    field costs little; a contact with the awake robot wakes them.

    ``stones`` replaces the drawn field by an explicit layout (a scenario that needs a
    stone of a given height under a given foot): each :class:`Stone` is built with its
    size and put back at its place, flat on the floor, at every episode; nothing is drawn
    from the random states, and the grid and range parameters are ignored.

    Raises:
        OutOfRangeError: a parameter outside its range, stones that cannot fit in
            their cells, or an explicit layout that is empty, holds something else than
            stones or has two overlapping footprints.
    """

    rows: int = 10
    cols: int = 6
    cell_m: float = 0.18
    x_start_m: float = 0.35
    half_extent_m: tuple[float, float] = (0.03, 0.06)
    half_height_m: tuple[float, float] = (0.01, 0.03)
    density_kgpm3: float = 2500.0
    friction: float = 0.8
    stones: tuple[Stone, ...] | None = None
    name: ClassVar[str] = "stones"

    def __post_init__(self) -> None:
        if self.stones is not None:
            object.__setattr__(self, "stones", _check_layout(self.stones))
        if not 1 <= self.rows <= 50:
            raise OutOfRangeError("rows", self.rows, "[1, 50]")
        if not 1 <= self.cols <= 50:
            raise OutOfRangeError("cols", self.cols, "[1, 50]")
        lo, hi = self.half_extent_m
        if not 0.005 <= lo <= hi:
            raise OutOfRangeError("half_extent_m", self.half_extent_m, "0.005 m <= lo <= hi")
        if np.hypot(hi, hi) > 0.5 * self.cell_m:
            raise OutOfRangeError(
                "cell_m", self.cell_m, f"[{2 * np.hypot(hi, hi):.4f}, inf) m for these stones"
            )
        lo, hi = self.half_height_m
        if not 0.002 <= lo <= hi <= 0.1:
            raise OutOfRangeError(
                "half_height_m", self.half_height_m, "0.002 m <= lo <= hi <= 0.1 m"
            )
        if not 0.3 <= self.x_start_m <= 10.0:
            raise OutOfRangeError("x_start_m", self.x_start_m, "[0.3, 10] m")
        if not 100.0 <= self.density_kgpm3 <= 20000.0:
            raise OutOfRangeError("density_kgpm3", self.density_kgpm3, "[100, 20000] kg/m³")
        if not 0.05 <= self.friction <= 3.0:
            raise OutOfRangeError("friction", self.friction, "[0.05, 3]")

    @property
    def spawn_height_m(self) -> float:
        return 0.0

    @property
    def n_stones(self) -> int:
        return self.rows * self.cols if self.stones is None else len(self.stones)

    def stone_names(self) -> tuple[str, ...]:
        """Body (and geom) names of the stones, row-major."""
        return tuple(f"stone_{i:03d}" for i in range(self.n_stones))

    def cell_centres_m(self) -> np.ndarray:
        """Centres (rows · cols, 2) of the drawn stones' cells in the world xy plane, m."""
        rows, cols = np.meshgrid(np.arange(self.rows), np.arange(self.cols), indexing="ij")
        x = self.x_start_m + (rows.ravel() + 0.5) * self.cell_m
        y = (cols.ravel() - 0.5 * (self.cols - 1)) * self.cell_m
        return np.stack([x, y], axis=1)

    def build(self, spec: mujoco.MjSpec, random_state: np.random.RandomState) -> None:
        add_ground(spec)
        spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
        if self.stones is not None:
            for name, stone in zip(self.stone_names(), self.stones, strict=True):
                pos = (*stone.centre_xy_m, stone.half_size_m[2])
                self._add_stone(spec, name, stone.half_size_m, STONE_RGBA, pos, stone.yaw_rad)
            return
        half_xy = random_state.uniform(*self.half_extent_m, size=(self.n_stones, 2))
        half_z = random_state.uniform(*self.half_height_m, size=self.n_stones)
        shade = random_state.uniform(0.45, 0.65, size=self.n_stones)
        centres = self.cell_centres_m()
        for i, name in enumerate(self.stone_names()):
            half_size = (half_xy[i, 0], half_xy[i, 1], half_z[i])
            rgba = (shade[i], shade[i] * 0.95, shade[i] * 0.9, 1.0)
            self._add_stone(spec, name, half_size, rgba, (*centres[i], half_z[i]))

    def _add_stone(
        self,
        spec: mujoco.MjSpec,
        name: str,
        half_size_m: Sequence[float],
        rgba: Sequence[float],
        pos_m: Sequence[float],
        yaw_rad: float | None = None,
    ) -> None:
        """One free box stone at ``pos_m`` in the model (:meth:`initialize_episode` places
        it for each episode), turned by ``yaw_rad`` about z if given."""
        body = spec.worldbody.add_body(name=name, pos=list(pos_m))
        if yaw_rad is not None:
            body.quat = [math.cos(0.5 * yaw_rad), 0.0, 0.0, math.sin(0.5 * yaw_rad)]
        body.add_freejoint(name=name)
        body.sleep = mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(half_size_m),
            density=self.density_kgpm3,
            rgba=list(rgba),
            contype=WORLD_CONTYPE,
            conaffinity=WORLD_CONAFFINITY,
            friction=[self.friction, 0.005, 0.0001],
        )

    def initialize_episode(
        self, physics: dm_mujoco.Physics, random_state: np.random.RandomState
    ) -> None:
        if self.stones is not None:
            self._place(physics, [(s.centre_xy_m, s.yaw_rad) for s in self.stones])
            return
        centres = self.cell_centres_m()
        yaw = random_state.uniform(-np.pi, np.pi, size=self.n_stones)
        unit = random_state.uniform(-1.0, 1.0, size=(self.n_stones, 2))
        model = physics.model
        places = []
        for i, name in enumerate(self.stone_names()):
            half_x, half_y, _ = model.geom(name).size
            # Keep the stone's footprint circle inside its cell: neighbours never touch.
            slack = 0.5 * self.cell_m - float(np.hypot(half_x, half_y))
            places.append((centres[i] + slack * unit[i], yaw[i]))
        self._place(physics, places)

    def _place(self, physics: dm_mujoco.Physics, places: Sequence[tuple]) -> None:
        """Put stone i at rest, flat on the floor, at ``places[i] = (centre_xy_m, yaw_rad)``."""
        model, data = physics.model, physics.data
        quat = np.empty(4)
        for name, (centre_xy, yaw) in zip(self.stone_names(), places, strict=True):
            adr = model.jnt_qposadr[model.joint(name).id]
            data.qpos[adr : adr + 2] = centre_xy
            data.qpos[adr + 2] = model.geom(name).size[2]
            mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 0.0, 1.0]), yaw)
            data.qpos[adr + 3 : adr + 7] = quat
            dof = model.jnt_dofadr[model.joint(name).id]
            data.qvel[dof : dof + 6] = 0.0

    def stone_positions_m(self, physics: dm_mujoco.Physics) -> np.ndarray:
        """Current stone centres (n_stones, 3) in the world, m."""
        model, data = physics.model, physics.data
        ids = [model.body(name).id for name in self.stone_names()]
        return data.xpos[ids].copy()

    def describe(self) -> dict[str, object]:
        if self.stones is not None:
            return {
                "name": self.name,
                "stones": [
                    {
                        "centre_xy_m": list(s.centre_xy_m),
                        "half_size_m": list(s.half_size_m),
                        "yaw_rad": s.yaw_rad,
                    }
                    for s in self.stones
                ],
                "density_kgpm3": self.density_kgpm3,
                "friction": self.friction,
            }
        return {
            "name": self.name,
            "rows": self.rows,
            "cols": self.cols,
            "cell_m": self.cell_m,
            "x_start_m": self.x_start_m,
            "half_extent_m": list(self.half_extent_m),
            "half_height_m": list(self.half_height_m),
            "density_kgpm3": self.density_kgpm3,
            "friction": self.friction,
        }
