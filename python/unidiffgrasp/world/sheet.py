"""Contact sheet of the procedural categories: one rendered scene per category
(the rig's camera, noise-free), cropped around the target and labelled, plus
one cell of generic shapes, in a grid. Makes docs/images/categories.png:

    python -m unidiffgrasp.world.sheet --out docs/images/categories.png
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np

from ..messages import load_rig
from .generate import make_scene
from .mesh import rot_z, translation
from .noise import DepthNoise
from .objects import CATEGORIES, GENERIC_KINDS, make_generic
from .render import MATERIAL_PLAIN, MATERIAL_WOOD, RenderMesh, render
from .scene import TABLE_COLOUR, SceneConfig, Table

ORDER = ("bottle", "knife", "screwdriver", "pan", "mug", "pliers", "kettle", "basin", "keyboard", "laptop", "pot")


def _crop(rgb: np.ndarray, mask: np.ndarray, cell: int, pad: int = 40) -> np.ndarray:
    ys, xs = np.nonzero(mask)
    side = max(ys.max() - ys.min(), xs.max() - xs.min()) + 2 * pad
    cy, cx = (ys.min() + ys.max()) // 2, (xs.min() + xs.max()) // 2
    H, W = mask.shape
    side = min(side, H)
    y0 = int(np.clip(cy - side // 2, 0, H - side))
    x0 = int(np.clip(cx - side // 2, 0, W - side))
    c = rgb[y0 : y0 + side, x0 : x0 + side]
    return cv2.resize(c, (cell, cell), interpolation=cv2.INTER_AREA if side > cell else cv2.INTER_CUBIC)


def _label(img: np.ndarray, text: str) -> np.ndarray:
    out = img.copy()
    for colour, width in (((25, 25, 25), 5), ((250, 250, 250), 2)):
        cv2.putText(out, text, (10, 28), cv2.FONT_HERSHEY_SIMPLEX, 0.8, colour, width, cv2.LINE_AA)
    return out


def _generic_cell(cell: int, seed: int) -> np.ndarray:
    rig = load_rig()
    table = Table(rig.table_top_z, rig.table_centre_xy, rig.table_size_xy)
    tm = table.mesh()
    items = [(tm, 1, np.zeros(len(tm.faces), np.int16), [TABLE_COLOUR], MATERIAL_WOOD)]
    mask_items = []
    rng = np.random.default_rng(seed)
    for i, kind in enumerate(GENERIC_KINDS):
        g = make_generic(rng, kind)
        x, y = 0.62 + 0.14 * (i // 3), 0.13 - 0.13 * (i % 3)
        s = g.shape.transformed(translation(x, y, table.top_z) @ rot_z(rng.uniform(-np.pi, np.pi)))
        items.append((s.mesh, 2 + i, s.face_part, s.face_colours(), MATERIAL_PLAIN))
        mask_items.append(2 + i)
    r = render(RenderMesh.build(items), rig.camera)
    return _crop(r.rgb, r.instance >= 2, cell)


def contact_sheet(out: Path, seed: int = 3, cell: int = 300, cols: int = 4) -> Path:
    cfg = SceneConfig(noise=DepthNoise(enabled=False), distractors=(0, 0))
    cells = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in ORDER:
            if name not in CATEGORIES:
                continue
            res = make_scene(name, seed, Path(tmp) / name, cfg)
            cells.append(_label(_crop(res.clean.rgb, res.clean.instance == 2, cell), name))
    cells.append(_label(_generic_cell(cell, seed), "generic shapes"))
    while len(cells) % cols:
        cells.append(np.full_like(cells[0], 70))
    grid = np.vstack([np.hstack(cells[i : i + cols]) for i in range(0, len(cells), cols)])
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), cv2.cvtColor(grid, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise OSError(f"{out}: could not write the image")
    return out


def _run(args: argparse.Namespace) -> int:
    path = contact_sheet(Path(args.out), args.seed, args.cell)
    print(f"{path}: {len(ORDER)} categories + generic shapes, seed {args.seed}")
    return 0


def register(subparsers) -> None:
    """Add the ``sheet`` subcommand to a parent parser's subparsers."""
    sp = subparsers.add_parser(
        "sheet", help="contact sheet of the object categories", description=__doc__.splitlines()[0]
    )
    _add_arguments(sp)
    sp.set_defaults(func=_run)


def _add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--out", default="docs/images/categories.png", help="output PNG (default: %(default)s)")
    ap.add_argument("--seed", type=int, default=3, help="scene seed of every category (default: %(default)s)")
    ap.add_argument("--cell", type=int, default=300, help="cell size in pixels (default: %(default)s)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m unidiffgrasp.world.sheet", description=__doc__.splitlines()[0])
    _add_arguments(ap)
    return _run(ap.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
