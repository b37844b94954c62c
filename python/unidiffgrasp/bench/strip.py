"""A strip of simulator frames around the target, for the README.

``unidiff_sim --frames DIR`` writes a scene-camera PNG every 0.1 s; this
picks ``--count`` of them evenly from the first to the last, crops a square
of ``--crop`` pixels around where the camera sees the target object (its
ground-truth mesh, from the scene folder; the object a quarter of the way up
from the bottom, so that the lift stays in view), scales each to ``--size``
and writes them side by side.

    build/unidiff_sim --scene demo/mug --result demo/mug/result.json --frames /tmp/frames
    python -m unidiffgrasp.bench.strip /tmp/frames --scene demo/mug --out docs/images/sim_mug_strip.png
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

from .judge import scene_target, target_mesh


def target_pixel(scene_dir: Path) -> tuple[int, int]:
    """Where the camera sees the centre of the target's ground-truth mesh (u, v)."""
    gt, _ = scene_target(scene_dir)
    centre = target_mesh(scene_dir).bounds.mean(axis=0)
    cam = gt["camera"]
    T = np.asarray(cam["T_base_camera"], float)
    p = T[:3, :3].T @ (centre - T[:3, 3])
    return int(round(cam["fx"] * p[0] / p[2] + cam["cx"])), int(round(cam["fy"] * p[1] / p[2] + cam["cy"]))


def make_strip(frames: list[Path], centre: tuple[int, int], count: int, crop: int, size: int) -> np.ndarray:
    picks = [frames[round(i * (len(frames) - 1) / max(1, count - 1))] for i in range(count)]
    tiles = []
    for f in picks:
        img = cv2.imread(str(f))
        if img is None:
            raise OSError(f"{f}: not an image")
        h, w = img.shape[:2]
        u0 = int(np.clip(centre[0] - crop // 2, 0, max(0, w - crop)))
        v0 = int(np.clip(centre[1] - 3 * crop // 4, 0, max(0, h - crop)))
        tiles.append(cv2.resize(img[v0 : v0 + crop, u0 : u0 + crop], (size, size), interpolation=cv2.INTER_AREA))
    return np.hstack(tiles)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m unidiffgrasp.bench.strip", description=__doc__.splitlines()[0])
    ap.add_argument("frames", type=Path, help="folder of frame_NNNN.png (unidiff_sim --frames)")
    ap.add_argument("--scene", type=Path, required=True, help="the scene folder (for the target's position)")
    ap.add_argument("--out", type=Path, required=True, help="PNG to write")
    ap.add_argument("--count", type=int, default=8, help="frames in the strip (default: 8)")
    ap.add_argument("--crop", type=int, default=360, help="side of the square cut from each frame, px (default: 360)")
    ap.add_argument("--size", type=int, default=220, help="side of each tile in the strip, px (default: 220)")
    args = ap.parse_args(argv)
    frames = sorted(args.frames.glob("frame_*.png"))
    if not frames:
        print(f"{args.frames}: no frame_*.png (write them with unidiff_sim --frames)", file=sys.stderr)
        return 2
    try:
        strip = make_strip(frames, target_pixel(args.scene), args.count, args.crop, args.size)
    except (OSError, KeyError, StopIteration) as e:
        print(f"strip: {e}", file=sys.stderr)
        return 2
    cv2.imwrite(str(args.out), strip)
    print(f"wrote {args.out}: {len(strip[0]) // args.size} of {len(frames)} frames")
    return 0


if __name__ == "__main__":
    sys.exit(main())
