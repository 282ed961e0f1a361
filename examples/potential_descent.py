"""Gradient descent on the thesis's 50x50 example maps (figs. 2.6-2.8) and on a navigation function.

Usage: ``python examples/potential_descent.py [OUT_DIR]`` (default: a new temporary folder).
Prints one line per descent and writes ``potential_descent.png``: for each map, the potential of
eq. 2.11 + 2.12 and the geodesic navigation function, with obstacles, goal, local minima and the
descent path from the Start.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auranav.fields.descent import descend  # noqa: E402
from auranav.fields.example_maps import figure_2_6_map, figure_2_8_map  # noqa: E402
from auranav.fields.grid_potential import local_minima, potential_map  # noqa: E402
from auranav.fields.navigation_function import navigation_function  # noqa: E402
from auranav.fields.potentials import EQ_2_11, EQ_2_12  # noqa: E402


def main(argv: list[str]) -> int:
    """Run the descents, print their outcomes, write the picture; return the exit code."""
    out = Path(argv[1]) if len(argv) > 1 else Path(tempfile.mkdtemp(prefix="auranav-"))
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(2, 2, figsize=(9, 9))
    for row, (name, example) in enumerate(
        [("fig. 2.6", figure_2_6_map()), ("fig. 2.8", figure_2_8_map())]
    ):
        maps = {
            "eq. 2.11 + 2.12": potential_map(
                example.obstacles,
                example.goal,
                resolution_m=example.resolution_m,
                attractive=EQ_2_11,
                repulsive=EQ_2_12,
            ),
            "navigation function": navigation_function(
                example.obstacles, example.goal, resolution_m=example.resolution_m
            ),
        }
        for col, (kind, pmap) in enumerate(maps.items()):
            result = descend(pmap, step_m=0.5, start_cell=example.start_cell)
            minima = local_minima(pmap.value, free=~example.obstacles)
            print(f"{name}, {kind}: {result.message}; {len(minima)} local minima")
            shown = np.where(np.isfinite(pmap.value), pmap.value, np.nan)
            ax = axes[row, col]
            ax.imshow(np.log1p(shown), cmap="viridis")
            ax.imshow(np.ma.masked_where(~example.obstacles, example.obstacles), cmap="autumn")
            ax.imshow(np.ma.masked_where(~example.goal, example.goal), cmap="winter")
            rc = pmap.frame.to_grid(result.path_m)
            ax.plot(rc[:, 1], rc[:, 0], "w-", lw=1.5)
            ax.plot(minima.cells[:, 1], minima.cells[:, 0], "m^", ms=6)
            ax.set_title(f"{name}, {kind}\n{result.outcome.value}", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
    fig.tight_layout()
    target = out / "potential_descent.png"
    fig.savefig(target, dpi=80)
    plt.close(fig)
    print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
