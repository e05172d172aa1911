"""The singularity study's plot: per path, each method's e_max and peak joint speed."""
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_study(rows: list[dict[str, Any]], output: str | Path) -> Path:
    """Plot e_max [cm] and the peak joint speed [rad/s] of each row into output (PNG).

    Log-scale bars with the limits on and black ticks with them off, one group per path.
    """
    paths = list(dict.fromkeys((r['robot'], r['path']) for r in rows))
    methods = list(dict.fromkeys(r['method'] for r in rows))
    by = {(r['robot'], r['path'], r['method'], r['limits']): r for r in rows}
    fig, axes = plt.subplots(2, 1, figsize=(13, 7.5), sharex=True)
    width = 0.8 / len(methods)
    x = np.arange(len(paths))
    for ax, key, label in ((axes[0], 'e_max_cm', 'e_max [cm]'),
                           (axes[1], 'joint_speed_peak', 'peak joint speed [rad/s]')):
        for m, method in enumerate(methods):
            xs = x - 0.4 + (m + 0.5) * width
            on = [by[(*p, method, 'on')][key] or np.nan for p in paths]
            off = [by[(*p, method, 'off')][key] or np.nan for p in paths]
            ax.bar(xs, on, width, label=method)
            ax.scatter(xs, off, marker='_', s=120, color='k', zorder=3,
                       label='limits off' if m == 0 else None)
        ax.set_yscale('log')
        ax.set_ylabel(label)
        ax.grid(True, axis='y', alpha=0.3)
    axes[0].legend(fontsize=8, ncol=4)
    axes[1].set_xticks(x, [f'{r}\n{p}' for r, p in paths], fontsize=8)
    fig.suptitle('Paths through and near singular configurations (50 Hz, ideal arm): '
                 'bars with joint limits on, ticks with them off')
    fig.tight_layout()
    out = Path(output)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
