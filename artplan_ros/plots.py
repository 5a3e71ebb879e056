"""The paper's Figures 6, 7 and 8: knowledge level k and output neurons N per sample.

One PNG per phase, k on the left axis and N on a second y-axis on the right, the
way the paper draws them. Uses the Agg backend (no display needed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

FIGURES = (
    ("fig6_organized.png", "train-organized",
     "Figure 6: k and N, training with the organised sequence of samples"),
    ("fig7_random.png", "train-random",
     "Figure 7: k and N, training with the random sequence of samples"),
    ("fig8_experienced.png", "test",
     "Figure 8: k and N, experienced robot on the random examples"),
)


def plot_phase(episodes: Sequence[dict], path: str | Path, title: str) -> Path:
    """Draw k (line, left axis) and N (steps, right axis) against the sample number."""
    eps = [e if isinstance(e, dict) else e.to_dict() for e in episodes]
    x = [int(e["index"]) + 1 for e in eps]
    k = [float(e["knowledge_level"]) for e in eps]
    n = [int(e["n_classes"]) for e in eps]
    fig, ax_k = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax_k.plot(x, k, color="tab:blue", marker=".", markersize=4, linewidth=1.4,
              label="knowledge level k")
    ax_k.set_xlabel("sample")
    ax_k.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax_k.set_ylabel("knowledge level k", color="tab:blue")
    ax_k.tick_params(axis="y", labelcolor="tab:blue")
    ax_k.grid(True, alpha=0.3)
    ax_n = ax_k.twinx()
    ax_n.step(x, n, where="post", color="tab:red", linewidth=1.4,
              label="output neurons N")
    ax_n.set_ylabel("number of output neurons N", color="tab:red")
    ax_n.tick_params(axis="y", labelcolor="tab:red")
    new = [(xi, ni) for xi, ni, e in zip(x, n, eps) if e["new_class"]]
    if new:
        ax_n.plot(*zip(*new), linestyle="none", marker="^", color="tab:red", markersize=5,
                  label="new class")
    if k:   # one scale on both axes: k ~ N when every class is solved as well as on average
        top = max(max(k), max(n), 1.0) * 1.15
        ax_k.set_ylim(0, top)
        ax_n.set_ylim(0, top)
    if x:
        ax_k.set_xlim(0.5, max(x) + 0.5)
    lines = ax_k.get_legend_handles_labels()
    lines2 = ax_n.get_legend_handles_labels()
    ax_k.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="lower right", fontsize=8)
    ax_k.set_title(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png")
    plt.close(fig)
    return path


def plot_experiment(episodes: Sequence, out_dir: str | Path) -> list[Path]:
    """The three figures of an experiment's results (phases missing are skipped)."""
    eps = [e if isinstance(e, dict) else e.to_dict() for e in episodes]
    paths = []
    for name, phase, title in FIGURES:
        sel = [e for e in eps if e["phase"] == phase]
        if sel:
            paths.append(plot_phase(sel, Path(out_dir) / name, title))
    return paths
