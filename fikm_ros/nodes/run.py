"""``main()`` the Jazzy way, shared by the executables: --help, spin, clean shutdown."""
from collections.abc import Callable
import os
import re
import signal
import sys
import tempfile
from typing import Any

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from fikm_ros.errors import FikmError


def wants_help(argv: list[str]) -> bool:
    """Return whether the non-ROS arguments ask for --help."""
    try:
        args = remove_ros_args(argv)[1:]
    except RuntimeError:  # rcl cannot parse them: rclpy.init will say why (init_ros)
        args = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    return any(a in ('-h', '--help') for a in args)


def parameter_help(name: str, summary: str, defaults: dict[str, Any]) -> str:
    """Return a --help text listing the node's parameters and their defaults."""
    lines = [f'usage: {name} [--ros-args -p NAME:=VALUE ... --params-file FILE -r FROM:=TO]',
             '', summary, '', 'parameters (defaults; documented in config/'
             f'{name}.yaml):']
    lines += [f'  {k:<32} {v!r}' for k, v in defaults.items()]
    return '\n'.join(lines)


def make_executor() -> Executor:
    """Return the executor the nodes spin: rclpy's single-threaded one.

    ``FIKM_EXECUTOR=events`` selects rclpy's experimental EventsExecutor instead:
    less CPU (fikm_node at 50 Hz: 6 % of a core instead of 9 to 10 % here), but its ``spin()``
    stalled in trials and once a node did not stop within 10 s of SIGINT, which cost the
    end of a recording. Recordings come first.
    """
    if os.environ.get('FIKM_EXECUTOR', '') == 'events':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:  # an rclpy without it
            return SingleThreadedExecutor()
        return EventsExecutor()
    return SingleThreadedExecutor()


#: Longest the spin waits before it looks at the stop flag again [s]. A node with a timer at
#: least this fast waits without a timeout: each timer callback ends a spin_once, and rclpy
#: adds a timer of its own to every wait set of a spin_once with one. fikm_node's cycle has
#: its own thread (fikm_ros.nodes.ticker): its executor waits in slices.
SPIN_SLICE_S = 0.25


class StopFlag:
    """Set by SIGINT or SIGTERM (:func:`stop_handler`), read by the spin loop."""

    requested = False


def _spin(node: Node, executor: Executor) -> None:
    """Spin one callback at a time until a stop signal or a shutdown."""
    executor.add_node(node)
    fast = any(t.timer_period_ns <= SPIN_SLICE_S * 1e9 for t in node.timers)
    timeout = None if fast else SPIN_SLICE_S
    while not StopFlag.requested and rclpy.ok():
        executor.spin_once(timeout_sec=timeout)


def stop_handler(signum: int, frame: object) -> None:
    """SIGINT or SIGTERM: ask the spin loop to end; the node then closes in the main flow.

    Only a flag is set. The handler runs in the main thread between any two bytecodes, also
    while the spin loop is inside ``Context.ok()``, which holds the context's lock (a plain
    ``threading.Lock``). ``rclpy.try_shutdown()`` takes that lock too: called from here, it
    could hang the node for good (a node did not stop in one run of the live tests in six).
    """
    StopFlag.requested = True


def init_ros(argv: list[str], **options: Any) -> None:
    """rclpy.init(argv); a ROS argument rcl cannot parse is one FikmError naming it.

    rcl also logs such an error on stderr itself, before rclpy raises: that output is held
    back while rcl starts, and passed on only when it started.
    """
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        sys.stderr.flush()
        os.dup2(held.fileno(), 2)
        try:
            rclpy.init(args=argv, **options)
            failed = None
        except RuntimeError as exc:  # rclpy's RCLError
            failed = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        if failed is not None:
            raise FikmError(f'bad ROS arguments: {rcl_reason(failed)}') from None
        held.seek(0)
        sys.stderr.buffer.write(held.read())
        sys.stderr.flush()


def rcl_reason(exc: BaseException) -> str:
    """Return what rcl said was wrong, without its source location."""
    text = str(exc).replace('failed to initialize rcl: ', '')
    text = text.replace('Failed to parse ROS arguments: ', '')
    return re.split(r'\. Error: |, at /', text)[0].strip()


def context_lock(context: Any) -> Any:
    """Return the lock an rclpy Context holds inside ``ok()`` (its private ``_lock``).

    For the test that the stop handler takes no lock the spin loop may hold; it fails
    loudly if rclpy renames it.
    """
    return context._lock


def spin_node(name: str, factory: Callable[[], Node], argv: list[str] | None = None) -> int:
    """Create the node and spin it until Ctrl-C or SIGTERM; a FikmError is one line, exit 1.

    The node's ``close()`` (if any) runs before it is destroyed, so recordings are finished
    and the arm is left holding. The signals only set a flag the spin loop reads
    (:func:`stop_handler`). rclpy's own handlers chain to Python's KeyboardInterrupt: raised at any
    point of a callback, that could stop the recorder half way through a write (a message
    counted in the file's statistics but not in its index, seen once in about twenty runs).
    """
    try:
        init_ros(argv if argv is not None else sys.argv,
                 signal_handler_options=SignalHandlerOptions.NO)
    except FikmError as exc:
        print(f'{name}: error: {exc}', file=sys.stderr)
        return 1
    StopFlag.requested = False
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, stop_handler)
    node = None
    code = 0
    try:
        node = factory()
        _spin(node, make_executor())
    except FikmError as exc:
        print(f'{name}: error: {exc}', file=sys.stderr)
        code = 1
    except ExternalShutdownException:
        pass
    except Exception:
        if rclpy.ok():
            raise  # a callback failed while running; after a shutdown signal, it is moot
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code
