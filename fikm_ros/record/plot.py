"""Plots of runs like the paper's Fig. 11-15: desired and actual paths, error over time."""
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from fikm_ros.record.runs import RunSeries  # noqa: E402

PROJECTIONS = ((0, 1, 'x', 'y'), (0, 2, 'x', 'z'))


def plot_runs(runs: list[tuple[str, RunSeries]], output: str | Path, title: str = '') -> Path:
    """Plot the paths (x-y and x-z) and the error [mm] over time of each run into output."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for k, (label, s) in enumerate(runs):
        tr = s.tracking
        style = '-' if k == 0 else '--'
        for ax, (i, j, a, b) in zip(axes[:2], PROJECTIONS):
            if k == 0:
                ax.plot(tr.target[:, i], tr.target[:, j], 'k:', lw=1.5, label='desired')
            ax.plot(tr.actual[:, i], tr.actual[:, j], style, lw=1, label=f'{label} actual')
            ax.set_xlabel(f'{a} [m]')
            ax.set_ylabel(f'{b} [m]')
            ax.set_aspect('equal', adjustable='datalim')
        axes[2].plot(tr.t - s.motion[0], tr.error * 1e3, style, lw=1,
                     label=f'{label} (ē {s.metrics.e_avg * 100:.3f} cm)')
    axes[2].set_xlabel('time from motion start [s]')
    axes[2].set_ylabel('|desired - actual| [mm]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    out = Path(output)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
