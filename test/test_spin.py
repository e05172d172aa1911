"""How the executables spin and stop (fikm_ros.nodes.run): Ctrl-C and SIGTERM end them cleanly."""
import os
import signal
import subprocess
import sys
import threading
import time

from live_helpers import DOMAIN_ID
import pytest
import rclpy

from fikm_ros.nodes import run

CHILD = """
import sys
from rclpy.node import Node
from fikm_ros.nodes.run import spin_node

class Busy(Node):
    def __init__(self):
        super().__init__('busy')
        self.create_timer(0.001, lambda: None)
        print('ready', flush=True)

    def close(self):
        print('closed', flush=True)

sys.exit(spin_node('busy', Busy, ['busy']))
"""


def test_stop_signal_takes_no_lock_the_spin_loop_may_hold():
    """The handler can run inside Context.ok(), which holds the context's lock: it must return.

    Python runs a signal handler in the main thread between two bytecodes, so also inside
    rclpy's ``with self._lock:`` blocks. A handler that called rclpy.try_shutdown() took that
    lock again there and hung the node for good.
    """
    rclpy.init()
    context = rclpy.get_default_context()
    done = threading.Event()

    def signal_inside_ok():
        with run.context_lock(context):  # what Context.ok() holds while the handler runs
            run.stop_handler(signal.SIGINT, None)
        done.set()

    try:
        threading.Thread(target=signal_inside_ok, daemon=True).start()
        assert done.wait(2.0), 'the stop handler blocked on the context lock'
        assert run.StopFlag.requested
    finally:
        run.StopFlag.requested = False
        rclpy.try_shutdown()  # and let the next init start a new default context


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_spinning_node_stops_on_signal_and_closes(sig):
    """A node spun by spin_node closes and exits 0 on SIGINT or SIGTERM, whenever it comes."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    for delay in (0.0, 0.05, 0.13):
        child = subprocess.Popen([sys.executable, '-c', CHILD], stdout=subprocess.PIPE,
                                 text=True, env=env)
        try:
            assert child.stdout.readline().strip() == 'ready'
            time.sleep(delay)
            child.send_signal(sig)
            assert child.wait(timeout=5.0) == 0
            assert child.stdout.read().split() == ['closed']
        finally:
            if child.poll() is None:
                child.kill()
                child.wait()
