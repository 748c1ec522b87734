"""Per-tick rigid-body terms of the A1 from pinocchio, in preallocated arrays."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from control.model import Robot

_LWA = pin.LOCAL_WORLD_ALIGNED


class WholeBodyTerms:
    """M, h, foot Jacobians and kinematics at (q, v).

    The controllers' hot path calls :meth:`update_dynamics` (M and h, all the compiled
    laws need) or :meth:`update_gravity` (h only); :meth:`update` also fills pinocchio's
    foot terms (tests, diagnostics, benchmarks).

    Attributes (valid after ``update``):
        mass_matrix: (18, 18) M. nle: (18,) Coriolis, centrifugal and gravity terms h.
        J_feet: (12, 18) foot-point linear Jacobians, world-aligned, legs stacked.
        drift_feet: (12,) foot classical accelerations at v̇ = 0, J̇ v (m/s²).
        foot_pos_world: (4, 3) foot sphere centres (m).
        foot_vel_world: (12,) foot velocities (m/s).
        R: (3, 3) base orientation (base to world). com_world: (3,) centre of mass (m).

    Args:
        model: the robot.
    """

    def __init__(self, model: Robot) -> None:
        self.robot = model
        self._model = model.model
        self._data = model.create_data()
        self._fids = [int(f) for f in model.foot_frame_ids]
        self.J_feet = np.zeros((12, 18))
        self.drift_feet = np.zeros(12)
        self.foot_pos_world = np.zeros((4, 3))
        self.foot_vel_world = np.zeros(12)
        self.R = np.eye(3)
        self.com_world = np.zeros(3)
        # Bound once: attribute access on pinocchio's Data builds a new proxy each time.
        self._oMf = self._data.oMf
        self._oMi = self._data.oMi
        self._com = self._data.com

    @property
    def mass_matrix(self) -> np.ndarray:
        return self._data.M

    @property
    def nle(self) -> np.ndarray:
        return self._data.nle

    def update_dynamics(self, q: np.ndarray, v: np.ndarray) -> None:
        """Refresh only M and h at (q, v) (what the compiled laws need from pinocchio)."""
        pin.crba(self._model, self._data, q)
        pin.nonLinearEffects(self._model, self._data, q, v)

    def update_gravity(self, q: np.ndarray, v: np.ndarray) -> None:
        """Refresh only h (Coriolis + gravity) at (q, v)."""
        pin.nonLinearEffects(self._model, self._data, q, v)

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Refresh every term at configuration q (19,) and velocity v (18,)."""
        m, d = self._model, self._data
        # computeAllTerms: M, nle, joint Jacobians, CoM; and data.a holds the v̇ = 0
        # accelerations, i.e. the drift terms we need for the contact rows.
        pin.computeAllTerms(m, d, q, v)
        pin.updateFramePlacements(m, d)
        for i, fid in enumerate(self._fids):
            J = pin.getFrameJacobian(m, d, fid, _LWA)
            self.J_feet[3 * i : 3 * i + 3] = J[:3]
            self.drift_feet[3 * i : 3 * i + 3] = pin.getFrameClassicalAcceleration(
                m, d, fid, _LWA
            ).linear
            self.foot_pos_world[i] = self._oMf[fid].translation
        np.dot(self.J_feet, v, out=self.foot_vel_world)
        self.R[:] = self._oMi[1].rotation
        self.com_world[:] = self._com[0]
