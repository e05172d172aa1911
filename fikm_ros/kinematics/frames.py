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

from fikm_ros.compiled import kernel
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics, Pose, chain_pass_into, unpacked
from fikm_ros.kinematics.transforms import Array, quat_to_matrix


@kernel
def pose_in_base(q: Array, f: Array, kinds: Array, position: Array, rotation: Array,
                 out: Array) -> None:
    """Write a pose given in a frame, position (3,) and rotation (3, 3), in the base frame.

    The frame is the tip of the chain packed in f and kinds (:attr:`Kinematics.packed`), of
    n joints, at the first n of q: out (12,) gets R_f R (row by row) then R_f p + p_f.
    """
    pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot = unpacked(f, kinds)
    n = pos.shape[0]
    p_f, r_f = np.empty(3), np.empty((3, 3))
    chain_pass_into(q[:n], pos, rot, axis, z_axis, prismatic, tip_pos, tip_rot, p_f, r_f,
                    np.empty((n, 3)), np.empty((n, 3)))
    for i in range(3):
        for k in range(3):
            out[3 * i + k] = r_f[i, 0] * rotation[0, k] + r_f[i, 1] * rotation[1, k] + \
                r_f[i, 2] * rotation[2, k]
        out[9 + i] = r_f[i, 0] * position[0] + r_f[i, 1] * position[1] + \
            r_f[i, 2] * position[2] + p_f[i]


@kernel
def quaternion_pose_in_base(q: Array, f: Array, kinds: Array, position: Array,
                            quaternion: Array, out: Array) -> None:
    """:func:`pose_in_base` of a pose whose rotation is the unit quaternion (x, y, z, w) (4,).

    Its matrix is :func:`fikm_ros.kinematics.transforms.quat_to_matrix`'s: the same
    operations in the same order, so the same bits (test_frames.py).
    """
    x, y, z, w = quaternion[0], quaternion[1], quaternion[2], quaternion[3]
    r = np.empty((3, 3))
    r[0, 0], r[0, 1], r[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
    r[1, 0], r[1, 1], r[1, 2] = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
    r[2, 0], r[2, 1], r[2, 2] = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
    pose_in_base(q, f, kinds, position, r, out)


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
        return self._kinematics_of(name).fk(np.asarray(q, dtype=float)[:k])

    def _kinematics_of(self, name: str) -> Kinematics:
        """Return the kinematics of the chain from the base to the frame (made once)."""
        kin = self._kinematics.get(name)
        if kin is None:
            c = self.chain
            k, offset = self._named[name]
            kin = Kinematics(Chain(c.name, c.base_frame, name, c.joints[:k], offset,
                                   c.home[:k], c.reach_bound, c.task))
            self._kinematics[name] = kin
        return kin

    def to_base(self, name: str, q: Array | None, position: Array,
                rotation: Array) -> tuple[Array, Array]:
        """Return a pose given in frame name, position (3,) and rotation (3, 3), in the base.

        q (n,): the joints the frame is taken at (None for a fixed frame). One compiled
        call for a frame that moves (:func:`pose_in_base`); all three float arrays.
        """
        if self._named[name][0] == 0:
            frame = self.pose(name)
            return frame.rotation @ position + frame.position, frame.rotation @ rotation
        return self._moving(pose_in_base, name, q, position, rotation)

    def quaternion_to_base(self, name: str, q: Array | None, position: Array,
                           quaternion: Array) -> tuple[Array, Array]:
        """:meth:`to_base` of a pose whose rotation is the unit quaternion (x, y, z, w) (4,).

        For a frame that moves, the rotation's matrix is made in the same compiled call
        (:func:`quaternion_pose_in_base`): a pose message in a link's frame costs little more
        than one in the base frame.
        """
        if self._named[name][0] == 0:
            return self.to_base(name, None, position, quat_to_matrix(quaternion))
        return self._moving(quaternion_pose_in_base, name, q, position, quaternion)

    def _moving(self, kernel: Callable[..., None], name: str, q: Array | None,
                position: Array, rotation: Array) -> tuple[Array, Array]:
        """Return kernel's pose (position (3,), rotation (3, 3)) in frame name, which moves."""
        if q is None:
            raise ValueError(f'frame {name!r} moves with the joints: give them')
        out = np.empty(12)
        kin = self._kinematics.get(name) or self._kinematics_of(name)
        kernel(q, *kin.packed, position, rotation, out)
        return out[9:], out[:9].reshape(3, 3)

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
