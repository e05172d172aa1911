"""The named frames of a robot model: the base, each link, the tip, and frames fixed to them.

A command (a pose, a twist) may be given in any of them. Each frame is (k, T): it is fixed
to the frame after the k-th joint's motion (0: the base), offset by T (4, 4). A frame with
k > 0 moves with the joints and is resolved at the measured joints.

Names: from a URDF, every link on the chain and every link joined to one of them by fixed
joints only (a ``world`` above the base, a flange or camera below the tip); from a DH file,
the base frame, ``link1`` .. ``linkN`` (the standard DH frame {i} at the end of link i) and
the tip frame.
"""
from collections.abc import Callable

import numpy as np

from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, Pose
from fikm_ros.kinematics.transforms import Array


class Frames:
    """Poses of a chain's named frames in its base frame."""

    def __init__(self, chain: Chain) -> None:
        """Collect the chain's frames: its own (``chain.frames``), the base and the tip."""
        self.chain = chain
        self._named: dict[str, tuple[int, Array]] = {
            chain.base_frame: (0, np.eye(4)), **dict(chain.frames),
            chain.tip_frame: (chain.n, chain.tip)}
        self._kinematics: dict[str, Kinematics] = {}

    @property
    def names(self) -> list[str]:
        """Every frame's name, sorted."""
        return sorted(self._named)

    def __contains__(self, name: str) -> bool:
        """Whether the model has a frame of that name."""
        return name in self._named

    def moving(self, name: str) -> bool:
        """Whether the frame moves with the joints (it is after at least one)."""
        return self._named[name][0] > 0

    def pose(self, name: str, q: Array | None = None) -> Pose:
        """Return the frame's pose in the base frame at the joints q (n,) (None: fixed ones)."""
        k, offset = self._named[name]
        if k == 0:
            return Pose(offset[:3, 3].copy(), offset[:3, :3].copy())
        if q is None:
            raise ValueError(f'frame {name!r} moves with the joints: give them')
        kin = self._kinematics.get(name)
        if kin is None:
            c = self.chain
            kin = Kinematics(Chain(c.name, c.base_frame, name, c.joints[:k], offset,
                                   c.home[:k], c.reach_bound, c.task))
            self._kinematics[name] = kin
        return kin.fk(np.asarray(q, dtype=float)[:k])

    def lookup(self, q: Array) -> Callable[[str], Array | None]:
        """Return name -> the frame's transform (4, 4) in the base frame at the joints q (n,).

        An empty name is the base frame; an unknown one gives None (a marker's ``frame_id``,
        :mod:`fikm_ros.collision.scene`).
        """
        def transform(name: str) -> Array | None:
            name = name or self.chain.base_frame
            if name not in self._named:
                return None
            p = self.pose(name, q)
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = p.rotation, p.position
            return t
        return transform
