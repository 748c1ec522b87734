"""Loose, uneven stones: free boxes a few cm high that move when stepped on."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import mujoco
import numpy as np

from mp_ompl.errors import OutOfRangeError
from sim.arenas.base import Arena, add_ground
from sim.model import WORLD_CONAFFINITY, WORLD_CONTYPE

if TYPE_CHECKING:
    from dm_control import mujoco as dm_mujoco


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

    Raises:
        OutOfRangeError: a parameter outside its range, or stones that cannot fit in
            their cells.
    """

    rows: int = 10
    cols: int = 6
    cell_m: float = 0.18
    x_start_m: float = 0.35
    half_extent_m: tuple[float, float] = (0.03, 0.06)
    half_height_m: tuple[float, float] = (0.01, 0.03)
    density_kgpm3: float = 2500.0
    friction: float = 0.8
    name: ClassVar[str] = "stones"

    def __post_init__(self) -> None:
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
        return self.rows * self.cols

    def stone_names(self) -> tuple[str, ...]:
        """Body (and geom) names of the stones, row-major."""
        return tuple(f"stone_{i:03d}" for i in range(self.n_stones))

    def cell_centres_m(self) -> np.ndarray:
        """Centres (n_stones, 2) of the stones' cells in the world xy plane, m."""
        rows, cols = np.meshgrid(np.arange(self.rows), np.arange(self.cols), indexing="ij")
        x = self.x_start_m + (rows.ravel() + 0.5) * self.cell_m
        y = (cols.ravel() - 0.5 * (self.cols - 1)) * self.cell_m
        return np.stack([x, y], axis=1)

    def build(self, spec: mujoco.MjSpec, random_state: np.random.RandomState) -> None:
        add_ground(spec)
        spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
        half_xy = random_state.uniform(*self.half_extent_m, size=(self.n_stones, 2))
        half_z = random_state.uniform(*self.half_height_m, size=self.n_stones)
        shade = random_state.uniform(0.45, 0.65, size=self.n_stones)
        centres = self.cell_centres_m()
        for i, name in enumerate(self.stone_names()):
            body = spec.worldbody.add_body(name=name, pos=[centres[i, 0], centres[i, 1], half_z[i]])
            body.add_freejoint(name=name)
            body.sleep = mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
            body.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[half_xy[i, 0], half_xy[i, 1], half_z[i]],
                density=self.density_kgpm3,
                rgba=[shade[i], shade[i] * 0.95, shade[i] * 0.9, 1.0],
                contype=WORLD_CONTYPE,
                conaffinity=WORLD_CONAFFINITY,
                friction=[self.friction, 0.005, 0.0001],
            )

    def initialize_episode(
        self, physics: dm_mujoco.Physics, random_state: np.random.RandomState
    ) -> None:
        model, data = physics.model, physics.data
        centres = self.cell_centres_m()
        yaw = random_state.uniform(-np.pi, np.pi, size=self.n_stones)
        unit = random_state.uniform(-1.0, 1.0, size=(self.n_stones, 2))
        quat = np.empty(4)
        for i, name in enumerate(self.stone_names()):
            geom = model.geom(name)
            half_x, half_y, half_z = geom.size
            # Keep the stone's footprint circle inside its cell: neighbours never touch.
            slack = 0.5 * self.cell_m - float(np.hypot(half_x, half_y))
            adr = model.jnt_qposadr[model.joint(name).id]
            data.qpos[adr : adr + 2] = centres[i] + slack * unit[i]
            data.qpos[adr + 2] = half_z
            mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 0.0, 1.0]), yaw[i])
            data.qpos[adr + 3 : adr + 7] = quat
            dof = model.jnt_dofadr[model.joint(name).id]
            data.qvel[dof : dof + 6] = 0.0

    def stone_positions_m(self, physics: dm_mujoco.Physics) -> np.ndarray:
        """Current stone centres (n_stones, 3) in the world, m."""
        model, data = physics.model, physics.data
        ids = [model.body(name).id for name in self.stone_names()]
        return data.xpos[ids].copy()

    def describe(self) -> dict[str, object]:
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
