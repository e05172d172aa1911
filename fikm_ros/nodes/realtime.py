"""A node's loop under real-time scheduling, as ros2_control's controller_manager runs its own.

ros2_control's ``thread_priority`` (default 50) puts the controller manager's loop under
``SCHED_FIFO``: a thread of that policy runs before every normally scheduled one, so a busy
machine (a compiler, a browser, a test on the other core) delays its wake-ups by microseconds,
not by the milliseconds of a shared time slice: with both cores of this 2-core machine held
by two busy loops, a thread sleeping 1 ms woke with a p99.9 of 1.25 ms under it, 4.93 ms
without (:mod:`fikm_ros.bench.stalls`). It cannot help when the machine itself stops (a
virtual machine's host taking its CPUs back, about 100 ms at a time there).

Linux lets a process do this with ``CAP_SYS_NICE`` (root) or an ``rtprio`` limit in
``/etc/security/limits.conf``; without them the thread keeps normal scheduling, and the node
says so. The kernel still throttles real-time threads to 95 % of a core
(``/proc/sys/kernel/sched_rt_runtime_us``), so a runaway loop cannot lock the machine.

Only the loop runs so: building the robot (its URDF, rule bases, collision shapes, MuJoCo
model: about a second of CPU) under ``SCHED_FIFO`` held every normally scheduled process off
its core for as long, and a loop of the same priority too. A thread sleeping 1 ms under
priority 50 (``python -m fikm_ros.bench.stalls --priority 50``) waited up to 110 ms while
sim_arm_node built the Panda under physics three times beside it under priority 50 (0.29 s
of stalls in 14 s), 13 ms with the building under normal scheduling. The nodes switch after
building, and :func:`normal_scheduling` covers a robot that arrives later.
"""
from collections.abc import Callable, Iterator
from contextlib import contextmanager
import os
import threading
from typing import Any

HOW = ('needs CAP_SYS_NICE or an rtprio limit, as ros2_control: '
       'https://control.ros.org/jazzy/doc/ros2_control/controller_manager/doc/userdoc.html')


def run_fifo(thread_id: int, priority: int) -> str:
    """Put thread thread_id (its native id, a Linux TID) under SCHED_FIFO at priority 1-99.

    Return '' when done or when priority is 0 (normal scheduling asked), else why not: the
    thread then keeps its normal scheduling.
    """
    if priority <= 0:
        return ''
    try:
        os.sched_setscheduler(thread_id, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as exc:  # no permission, or not Linux
        return f'{exc} ({HOW})'
    return ''


def process_threads() -> list[int]:
    """Return the ids of this process's threads (Linux; [] elsewhere)."""
    try:
        return [int(t) for t in os.listdir('/proc/self/task')]
    except OSError:
        return []


def thread_name(thread_id: int) -> str:
    """Return a thread's name as Linux keeps it (its ``comm``; '' where unknown)."""
    try:
        with open(f'/proc/self/task/{thread_id}/comm') as comm:
            return comm.read().strip()
    except OSError:
        return ''


def dds_threads_fifo(priority: int) -> str:
    """Put this process's DDS threads (Fast DDS names them ``dds.*``) under SCHED_FIFO.

    For a process that only listens and streams beside the nodes (the tests' and the demo's
    monitor): its receiving threads then never wait behind normally scheduled work, so what
    the nodes publish is taken as it comes. Return '' when done, else why not (as
    :func:`run_fifo`).
    """
    whys = [run_fifo(tid, priority) for tid in process_threads()
            if thread_name(tid).startswith('dds.')]
    return next((w for w in whys if w), '')


@contextmanager
def fifo(priority: int) -> Iterator[None]:
    """Run the body with the calling thread under SCHED_FIFO at priority, then as before.

    Where Linux does not allow it (or priority is 0), the body runs as the thread was.
    """
    with _switched(lambda tid, policy: policy != os.SCHED_FIFO and priority > 0
                   and not run_fifo(tid, priority)):
        yield


def log_fifo(logger: Any, what: str, priority: int) -> None:
    """Put every thread of this process under SCHED_FIFO (:func:`run_fifo`); log the outcome.

    Every thread, not only the loop's: in Python the loop needs the GIL, and a thread of normal
    priority that holds it while the machine is busy would hold the loop back. Threads started
    later inherit the policy.
    """
    whys = [run_fifo(tid, priority) for tid in process_threads()] or ['no /proc/self/task']
    why = next((w for w in whys if w), '')
    if why:
        logger.warning(f'thread_priority {priority}: {what} keeps normal scheduling and may '
                       f'be late on a busy machine: {why}')
    elif priority > 0:
        logger.info(f'{what} runs under SCHED_FIFO, priority {priority}')


@contextmanager
def normal_scheduling() -> Iterator[None]:
    """Run the body under normal scheduling, then give the calling thread its policy back.

    For one-off work in a thread under SCHED_FIFO (a robot built when /robot_description
    arrives): it then waits its turn like any other process instead of holding a core.
    """
    def lower(tid: int, policy: int) -> bool:
        if policy == os.SCHED_OTHER:
            return False
        os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
        return True
    with _switched(lower):
        yield


@contextmanager
def _switched(switch: Callable[[int, int], bool]) -> Iterator[None]:
    """Run the body after switch(tid, policy) of the calling thread (Linux only).

    Where it switched (returned True), the thread gets its policy and priority back after the
    body, even after an error.
    """
    tid = threading.get_native_id()
    try:
        policy, param = os.sched_getscheduler(tid), os.sched_getparam(tid)
    except (OSError, AttributeError):  # not Linux
        yield
        return
    if not switch(tid, policy):
        yield
        return
    try:
        yield
    finally:
        os.sched_setscheduler(tid, policy, param)
