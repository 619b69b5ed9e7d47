#!/usr/bin/env python3
"""Per-frame brightness of Pomona datasets against the field photographs' (FACTS.md: mean 8-bit
luminance 18 - 160, median about 42): the mean luminance (Rec.601 weights) of each frame's colour
image, its median and range per dataset and per condition, and a histogram as a PNG.

    tools/experiments/luminance_histogram.py DIR [DIR ...] --out hist.png [--labels A,B]
"""
import argparse
import glob
import json
import os
import sys

import numpy as np
from PIL import Image


def frame_luminance(directory):
    """(condition, mean luminance) of every finished frame of a dataset folder."""
    out = []
    for label_path in sorted(glob.glob(os.path.join(directory, "labels", "*.json"))):
        with open(label_path) as f:
            condition = json.load(f).get("condition", "nominal")
        name = os.path.splitext(os.path.basename(label_path))[0] + ".png"
        rgb = np.asarray(Image.open(os.path.join(directory, "rgb", name)).convert("RGB"), dtype=np.float64)
        out.append((condition, float((rgb @ np.array([0.299, 0.587, 0.114])).mean())))
    if not out:
        sys.exit(f"luminance_histogram: no frames in '{directory}'")
    return out


def describe(name, values):
    v = np.asarray(values)
    return (f"{name}: {len(v)} frames, mean luminance {v.min():.1f} - {v.max():.1f}, median {np.median(v):.1f}, "
            f"10th - 90th percentile {np.percentile(v, 10):.1f} - {np.percentile(v, 90):.1f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("datasets", nargs="+", help="dataset folders written by pomona dataset")
    parser.add_argument("--out", required=True, help="histogram PNG to write")
    parser.add_argument("--labels", help="comma-separated legend names, one per dataset")
    args = parser.parse_args()
    labels = args.labels.split(",") if args.labels else [os.path.basename(d.rstrip("/")) for d in args.datasets]
    if len(labels) != len(args.datasets):
        sys.exit("luminance_histogram: --labels needs one name per dataset")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.6), dpi=110)
    ax.axvspan(18, 160, color="0.9", label="field photographs' range (FACTS.md)")
    ax.axvline(42, color="0.4", linestyle="--", linewidth=1, label="field photographs' median")
    bins = np.arange(0, 256 + 8, 8)
    for directory, label in zip(args.datasets, labels):
        frames = frame_luminance(directory)
        values = [v for _, v in frames]
        print(describe(label, values))
        for condition in sorted({c for c, _ in frames}):
            print("  " + describe(condition, [v for c, v in frames if c == condition]))
        ax.hist(values, bins=bins, histtype="step", linewidth=1.6,
                label=f"{label} (median {np.median(values):.0f})")
    ax.set_xlabel("mean 8-bit luminance of a frame")
    ax.set_ylabel("frames")
    ax.set_xlim(0, 255)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
