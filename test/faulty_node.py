"""fikm_node with a method whose mapping raises for a while: the fault-injection test's node.

Usage: faulty_node.py AFTER COUNT [ROS arguments]. The mapping (FIKM's closed form, through
the rule-free path) raises on its calls AFTER .. AFTER + COUNT - 1, then works again.
"""
import sys

from fikm_ros import mapping
from fikm_ros.mapping import MethodSpec, fikm_indirect
from fikm_ros.nodes import fikm_node


class Faulty:
    """FIKM's mapping that fails for COUNT calls after AFTER."""

    def __init__(self, after: int, count: int) -> None:
        """Fail on calls after .. after + count - 1."""
        self.after, self.count, self.calls = after, count, 0

    def __call__(self, dr, jac):
        """Map, or raise while the fault lasts."""
        self.calls += 1
        if self.after <= self.calls < self.after + self.count:
            raise FloatingPointError(f'injected fault {self.calls - self.after + 1} of '
                                     f'{self.count}')
        return fikm_indirect(dr, jac)


if __name__ == '__main__':
    after, count = int(sys.argv[1]), int(sys.argv[2])
    faulty = Faulty(after, count)
    spec = MethodSpec('faulty', 'faulty', lambda _r, _d: faulty, adaptive_gain=True)
    mapping.REGISTRY['faulty'] = spec  # one registry entry: the node offers it as a mode
    mapping.MODES['faulty'] = 'faulty'
    sys.exit(fikm_node.main([sys.argv[0], *sys.argv[3:]]))
