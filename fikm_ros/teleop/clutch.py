"""Clutched teleoperation with an absolute pose device, and motion scaling.

A VR controller, a tracker or a haptic stylus publishes where it is, not how fast it moves.
While the clutch is engaged, the target is the arm's pose at engagement moved by
``motion_scale`` times the device's displacement since engagement, and turned by
``rotation_scale`` times its turn (both in the base frame). Released, the target holds
where it was; engaged again, both poses are taken anew, so the arm does not jump: the
operator can re-grip, as with a mouse lifted off its pad.
"""
from dataclasses import dataclass

import numpy as np

from fikm_ros.controller import Target
from fikm_ros.kinematics.fk import Pose
from fikm_ros.kinematics.transforms import axis_angle_matrix, rotation_vector


@dataclass
class Clutch:
    """The clutch's state: engaged or not, the device's last pose, the poses at engagement.

    Attributes:
        engaged: The clutch is held.
        device: The device's newest pose, in the base frame (None: none yet).
        anchor: (device pose, arm pose) at engagement; None until the first cycle after it.
        held: The target as the clutch was released (what the arm holds to).

    """

    engaged: bool = False
    device: Pose | None = None
    anchor: tuple[Pose, Pose] | None = None
    held: Target | None = None

    def set(self, engaged: bool, current: Target | None) -> None:
        """Engage or release; current is the target now (kept on release)."""
        if engaged and not self.engaged:
            self.anchor = None  # taken at the next cycle, from the arm's pose then
        if not engaged and self.engaged:
            self.held = current
        self.engaged = engaged

    def target(self, ee: Pose, motion_scale: float, rotation_scale: float) -> Target | None:
        """Return this cycle's target given the arm's pose ee, or None for none yet.

        Engaged with a device pose: the anchor's arm pose moved by the scaled displacement.
        Released: the target held at release (None if the clutch was never engaged).
        """
        if not self.engaged or self.device is None:
            return self.held
        if self.anchor is None:
            self.anchor = (self.device, Pose(ee.position.copy(), ee.rotation.copy()))
        device0, arm0 = self.anchor
        position = arm0.position + motion_scale * (self.device.position - device0.position)
        turn = rotation_vector(self.device.rotation @ device0.rotation.T) * rotation_scale
        angle = float(np.linalg.norm(turn))
        rotation = arm0.rotation if angle == 0.0 else \
            axis_angle_matrix(turn / angle, angle) @ arm0.rotation
        self.held = Target(position, rotation)
        return self.held

    def restart(self) -> None:
        """Start again from the arm, after another source: nothing held, new anchor poses.

        The clutch itself stays as the operator holds it.
        """
        self.anchor, self.held = None, None
