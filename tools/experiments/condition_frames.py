#!/usr/bin/env python3
"""One frame of each condition of a Pomona dataset side by side (a row per camera, a column per
condition, as `pomona dataset --conditions each` writes them), captioned, as a PNG.

    tools/experiments/condition_frames.py DIR --out frames.jpg [--width 320] [--skip N]
"""
import argparse
import glob
import json
import os
import sys

from PIL import Image, ImageDraw


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", help="dataset folder written by pomona dataset")
    parser.add_argument("--out", required=True, help="PNG to write")
    parser.add_argument("--width", type=int, default=320, help="width of each frame in the picture, px")
    parser.add_argument("--skip", type=int, default=0, help="frames of each condition and camera to pass over first")
    args = parser.parse_args()
    order = ["nominal", "front_lit", "backlit", "overcast", "low_sun", "dusk"]
    chosen = {}
    seen = {}
    for label_path in sorted(glob.glob(os.path.join(args.dataset, "labels", "*.json"))):
        with open(label_path) as f:
            label = json.load(f)
        key = (label["camera"]["name"], label.get("condition", "nominal"))
        seen[key] = seen.get(key, 0) + 1
        if key not in chosen and seen[key] > args.skip:
            chosen[key] = os.path.join(args.dataset, "rgb", label["file_name"])
    conditions = [c for c in order if any(k[1] == c for k in chosen)]
    cameras = [c for c in ("base", "wrist") if any(k[0] == c for k in chosen)]
    if not conditions:
        sys.exit(f"luminance: no frames in '{args.dataset}'")
    w = args.width
    h = w * 3 // 4
    sheet = Image.new("RGB", (w * len(conditions), (h + 18) * len(cameras)), "white")
    draw = ImageDraw.Draw(sheet)
    for r, camera in enumerate(cameras):
        for c, condition in enumerate(conditions):
            path = chosen.get((camera, condition))
            if not path:
                continue
            sheet.paste(Image.open(path).convert("RGB").resize((w, h)), (c * w, r * (h + 18) + 18))
            draw.text((c * w + 4, r * (h + 18) + 3), f"{condition}, {camera}", fill="black")
    sheet.save(args.out, quality=88) if args.out.lower().endswith((".jpg", ".jpeg")) else sheet.save(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
