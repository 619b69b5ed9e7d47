#!/usr/bin/env python3
"""Renders a scenario's base-camera frame and a wrist-camera frame as numpy arrays, prints what they
hold, and shows them with matplotlib where it is installed (or saves them with --out).

    PYTHONPATH=build/python python3 examples/python/render_frames.py scenarios/quickstart.yaml
"""
import argparse
import os

import numpy as np

import pomona


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help="scenario YAML file")
    ap.add_argument("--seed", type=int, default=None, help="replaces the scenario's seed")
    ap.add_argument("--out", default=None, help="save the figure (PNG) here instead of showing it")
    args = ap.parse_args()

    s = pomona.Scenario.load(args.scenario, seed=args.seed)
    base = pomona.render(s, camera="base")
    # The wrist camera 0.4 m in front of the fruit nearest the base camera, looking at it.
    orchard = pomona.generate_orchard(s)
    eye = base["X_WC"][:3, 3]
    nearest = orchard.fruit_centres[np.argmin(np.linalg.norm(orchard.fruit_centres - eye, axis=1))]
    z = nearest - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    X_WC = np.eye(4)
    X_WC[:3, 0], X_WC[:3, 1], X_WC[:3, 2] = x, np.cross(z, x), z  # optical frame: x right, y down
    X_WC[:3, 3] = nearest - 0.4 * z
    wrist = pomona.render(s, camera="wrist", X_WC=X_WC)

    for name, f in (("base", base), ("wrist", wrist)):
        d = f["depth"]
        print(f"{name:5s}  rgb {f['rgb'].shape} {f['rgb'].dtype}, mean {f['rgb'].mean():.1f}; "
              f"depth {d.dtype}, {np.count_nonzero(d) / d.size:.0%} valid, "
              f"{d[d > 0].min():.2f} - {d.max():.2f} m; {len(f['fruits'])} fruit labelled, "
              f"{len(np.unique(f['instances'])) - 1} instances in view")

    try:
        import matplotlib
        if args.out:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (apt install python3-matplotlib): not showing the frames")
        return
    fig, axes = plt.subplots(2, 3, figsize=(12, 6))
    for row, (name, f) in enumerate((("base", base), ("wrist", wrist))):
        axes[row, 0].imshow(f["rgb"])
        axes[row, 1].imshow(np.where(f["depth"] > 0, f["depth"], np.nan), cmap="viridis")
        axes[row, 2].imshow(f["instances"], cmap="tab20", interpolation="nearest")
        for ax, what in zip(axes[row], ("rgb", "depth (m)", "instances")):
            ax.set_title(f"{name} {what}")
            ax.axis("off")
    fig.tight_layout()
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        fig.savefig(args.out, dpi=80)
        print(f"wrote {args.out}")
    else:
        plt.show()


if __name__ == "__main__":
    main()
