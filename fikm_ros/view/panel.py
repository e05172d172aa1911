"""fikm_view's control panel: fikm_node's state and why, live plots, pause, resume, reset.

ROS-free: the node hands it each ``~/status`` as values and gets the buttons as callbacks.
"""
from collections import deque
from collections.abc import Callable
import math
from typing import Any

import numpy as np
import viser

#: A DiagnosticStatus level in words.
LEVEL = {0: 'OK', 1: 'WARN', 2: 'ERROR'}


class Panel:
    """The status text, the error and gain plots, and the buttons."""

    def __init__(self, server: viser.ViserServer, on_pause: Callable[[bool], None],
                 on_reset: Callable[[], None], history: int = 300) -> None:
        """Add the panel's parts; the buttons call on_pause(True/False) and on_reset()."""
        self.state = server.gui.add_markdown('**fikm_node**: no status yet')
        self.detail = server.gui.add_markdown('')
        pause = server.gui.add_button('Pause', hint='fikm_node ~/pause true: hold the arm')
        resume = server.gui.add_button('Resume', hint='fikm_node ~/pause false')
        reset = server.gui.add_button('Reset', hint='fikm_node ~/reset: target := where the '
                                                    'arm is; filters cleared')
        pause.on_click(lambda _: on_pause(True))
        resume.on_click(lambda _: on_pause(False))
        reset.on_click(lambda _: on_reset())
        self.reply = server.gui.add_markdown('')
        self._t: deque[float] = deque(maxlen=history)
        self._error: deque[float] = deque(maxlen=history)
        self._gain: deque[float] = deque(maxlen=history)
        empty = (np.array([-1.0, 0.0]), np.zeros(2))
        x_axis: Any = {'x': {'time': False}}  # seconds, not dates
        self.error_plot = server.gui.add_uplot(
            empty, ({'label': 't [s]'}, {'label': 'error [mm]', 'stroke': 'red', 'width': 2}),
            title='tracking error [mm]', aspect=2.0, scales=x_axis)
        self.gain_plot = server.gui.add_uplot(
            empty, ({'label': 't [s]'}, {'label': 'K', 'stroke': 'blue', 'width': 2}),
            title='adaptive gain K (Table I)', aspect=2.0, scales=x_axis)
        self._last = ('', 0, '')

    def status(self, t: float, state: str, level: int, detail: str, error_m: float,
               gain: float) -> None:
        """Take one ~/status (t [s], its values); NaN error or gain when not tracking."""
        self._last = (state, level, detail)
        self._t.append(t)
        self._error.append(error_m * 1e3 if math.isfinite(error_m) else math.nan)
        self._gain.append(gain if math.isfinite(gain) else math.nan)

    def said(self, text: str) -> None:
        """Show what a button's service call answered."""
        self.reply.content = text

    def draw(self) -> None:
        """Redraw the text and the plots (a few times a second)."""
        state, level, detail = self._last
        if state:
            self.state.content = f'**fikm_node**: {state} ({LEVEL.get(level, "ERROR")})'
            self.detail.content = detail
        if len(self._t) >= 2:
            t = np.array(self._t) - self._t[-1]
            for plot, values in ((self.error_plot, self._error), (self.gain_plot, self._gain)):
                y = np.array(values)
                a, b = _last_run(np.isfinite(y))  # NaN: not tracking; no line across it
                if b - a >= 2:
                    plot.data = (t[a:b], y[a:b])


def _last_run(finite: np.ndarray) -> tuple[int, int]:
    """Return the slice (a, b) of the last run of True in finite (empty: (0, 0))."""
    idx = np.flatnonzero(finite)
    if not idx.size:
        return 0, 0
    b = int(idx[-1]) + 1
    gaps = np.flatnonzero(~finite[:b])
    return (int(gaps[-1]) + 1 if gaps.size else 0), b
