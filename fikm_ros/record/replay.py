"""``fikm replay``: feed a bag's inputs through the core, cycle by cycle, and compare.

The node writes, in the order it handles them, each input as it takes it and each cycle's
outputs (all with the cycle's time as log time). Replaying therefore rebuilds the same
events in the same order and calls :meth:`Teleop.cycle` at the same times; the commands it
gives must equal the recorded ones exactly: every field, every float bit for bit (the
messages are compared decoded, as CDR padding bytes are not defined: the command and poses
as their values, the strings and lengths and then the stamp and floats).
"""
from collections.abc import Callable
from dataclasses import dataclass
import json
import math
from pathlib import Path
import time
from typing import Any

from fikm_ros.collision.load import collision_guard
from fikm_ros.mapping import rulebases_for
from fikm_ros.msgs import convert, layouts
from fikm_ros.msgs.convert import OutputContext
from fikm_ros.msgs.plain import PLAIN
from fikm_ros.msgs.roles import (
    CYCLE_OUTPUTS,
    INPUT_ROLES,
    ROLES,
    cycle_messages,
    event,
    layout_event,
)
from fikm_ros.record.bag import Bag, BagError, Raw, decode, decode_plain
from fikm_ros.record.recorder import Recorder
from fikm_ros.teleop.params import (
    coerce,
    command_order,
    default_parameters,
    load_chain,
    teleop_config,
)
from fikm_ros.teleop.session import Teleop

#: Parameters added after bags were first recorded, with the values that reproduce a bag
#: recorded without them (the loop of those versions).
BEFORE = {'loop': 'measured', 'acceleration_limits': [], 'gain_reading': 'relative',
          'iterations': 1, 'twist_timeout_s': 0.0, 'preset': '', 'collision': 'false',
          'settle_gain': 0.0, 'wrist_band_rad': 0.0}

#: Roles whose messages a replay regenerates and compares exactly.
EXACT = tuple(r for r in CYCLE_OUTPUTS if ROLES[r].recorded)  # commands, views


@dataclass
class ReplayResult:
    """What a replay found."""

    cycles: int
    compared: int  # output messages compared field by field, floats exactly
    mismatches: int
    first_mismatch: str  # '' when none
    seconds: float
    cycle_cpu_us: float = math.nan  # asleep between cycles: median CPU time of a cycle [µs]

    @property
    def matches(self) -> bool:
        """Whether every compared output was identical."""
        return self.mismatches == 0

    @property
    def cycles_per_s(self) -> float:
        """Replay speed."""
        return self.cycles / self.seconds if self.seconds > 0 else float('inf')


def _same(want: Raw, msg: Any, read: Callable[[Raw], Any], by_values: bool) -> bool:
    """Whether the recorded message want is msg (by_values: msg is its values, shape and numbers).

    By want's kept layout where it has one, else decoded by read (which keeps one).
    """
    if by_values:
        if want.schema not in layouts.VALUES:
            return False
        kept = layouts.values(want.schema, want.data)
        return (layouts.VALUES[want.schema](read(want)) if kept is None else kept) == msg
    same = layouts.matches(want.schema, want.data, msg)
    return read(want) == msg if same is None else same


def build_teleop(bag: Bag) -> tuple[Teleop, dict[str, Any], dict[str, str]]:
    """Return the loop the bag was recorded with, its parameters and topic names."""
    run = bag.run
    if 'parameters' not in run or 'topics' not in run:
        raise BagError(f'{bag.path}: no fikm_ros run metadata (not recorded by fikm_ros?)')
    defaults = default_parameters('fikm_node')
    params = coerce({**defaults, **BEFORE, **json.loads(run['parameters'])}, defaults)
    chain = load_chain(params)
    config = teleop_config(params, chain)
    rbs = rulebases_for(chain, chain.task, config.controller.method, params['rules_path'])
    teleop = Teleop(chain, config, rbs, collision_guard(params, chain))
    teleop.controller.warm_up()  # load the compiled kernels before the timed loop
    return teleop, params, json.loads(run['topics'])


def replay(bag: Bag, output: str | Path | None = None, asleep_s: float = 0.0) -> ReplayResult:
    """Replay bag through the core; optionally write the result as a bag.

    As fast as it goes, or (asleep_s > 0) asleep that long before each cycle's inputs, as
    fikm_node is between its cycles, each cycle's CPU time measured from its first input to
    its compare (the median is ``cycle_cpu_us``; ``seconds`` then counts the sleeps too). A
    cycle that starts after a sleep finds the caches cold: ``make bench`` reports both.
    """
    teleop, params, topics = build_teleop(bag)
    order = command_order(params['command_joint_names'], teleop.chain)
    enabled = ['commands_topic'] if params['commands_topic'] else []
    role_of = {name: role for role, name in topics.items()}
    recorded: dict[tuple[int, str], Raw] = {}
    for raw in bag.messages:
        role = role_of.get(raw.topic, '')
        if role in EXACT:
            recorded[(raw.log_time, role)] = raw
    writer = None
    # Without an output bag, messages are read and rebuilt as plain objects (fast); an output
    # bag needs ROS messages to write.
    read, kinds = decode_plain, PLAIN
    if output is not None:
        meta = dict(bag.run, source='fikm replay')
        writer = Recorder(output, meta)
        read, kinds = decode, convert.ROS
    cycles = compared = mismatches = 0
    first = ''
    done: set[int] = set()
    produced: set[tuple[int, str]] = set()
    cpu: list[int] = []
    asleep = asleep_s > 0
    woke = -1  # asleep: thread CPU time [ns] when this cycle's first input came; -1: none yet

    def wake() -> int:
        time.sleep(asleep_s)
        return time.thread_time_ns()
    started = time.perf_counter()
    inputs = {topic: role for topic, role in role_of.items() if role in INPUT_ROLES}
    outputs = {topic for topic, role in role_of.items() if role and role not in INPUT_ROLES}
    exact = set(EXACT)
    by_values = {r: writer is None and ROLES[r].values_out is not None for r in EXACT}
    names, base = teleop.chain.joint_names, teleop.chain.base_frame
    for raw in sorted(bag.messages, key=lambda m: m.sequence):
        taken = inputs.get(raw.topic)
        if taken is not None:
            if asleep and woke < 0:
                woke = wake()
            # By the kept layout where it can; an output bag needs the message to write.
            ev = layout_event(taken, raw.schema, raw.data, raw.log_time) if writer is None \
                else None
            if ev is None:
                msg = read(raw)
                ev = event(taken, msg, raw.log_time)
                if writer is not None:
                    writer.write(raw.topic, msg, raw.log_time)
            teleop.handle(ev)
        elif raw.topic in outputs and raw.log_time not in done:
            done.add(raw.log_time)
            if asleep and woke < 0:
                woke = wake()
            out = teleop.cycle(raw.log_time * 1e-9)
            cycles += 1
            msgs = cycle_messages(out, OutputContext(names, base, raw.log_time, kinds, order),
                                  enabled, as_values=writer is None)
            if writer is not None:
                msgs['status'] = convert.status(out, 'fikm replay', teleop.chain.name, 0.0)
            for out_role, msg in msgs.items():
                if writer is not None:
                    writer.write(topics[out_role], msg, raw.log_time)
                if out_role not in exact:
                    continue
                key = (raw.log_time, out_role)
                want = recorded.get(key)
                produced.add(key)
                compared += 1
                if want is None or not _same(want, msg, read, by_values[out_role]):
                    mismatches += 1
                    first = first or (f'cycle {cycles} at {raw.log_time} ns: {out_role} '
                                      f'{"not recorded" if want is None else "differs"}')
            if asleep:
                cpu.append(time.thread_time_ns() - woke)
                woke = -1
    seconds = time.perf_counter() - started
    if writer is not None:
        writer.close()
    missing = [key for key in recorded if key[0] in done and key not in produced]
    if missing:
        mismatches += len(missing)
        first = first or f'{len(missing)} recorded outputs were not produced ({missing[0][1]})'
    middle = sorted(cpu)[len(cpu) // 2] * 1e-3 if cpu else math.nan
    return ReplayResult(cycles, compared, mismatches, first, seconds, middle)
