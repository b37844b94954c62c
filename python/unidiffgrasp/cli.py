"""The ``unidiffgrasp`` console script: one subcommand per job.

unidiffgrasp scene --category mug --seed 3 --out DIR    render a synthetic scene with ground truth
unidiffgrasp task "I'm thirsty" --scene DIR --out T     instruction -> task.json (offline reasoner or a VLM)
unidiffgrasp run "I'd like to stew some soup" --scene DIR   task, then the grasp binary, then a summary
unidiffgrasp dataset --out DIR [--objects 2000]            training data: objects, partial views, labelled grasps
unidiffgrasp sheet --out docs/images/categories.png       contact sheet of the object categories
unidiffgrasp train --data DIR --out CKPT [--preset tiny]   train the grasp energy (progress, validation, checkpoints)
unidiffgrasp export --checkpoint CKPT --out W             weights file for the C++ runtime (+ parity fixture)
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from .messages import MessageError, load_rig
from .reasoning.decision import ReasonerError


def _cmd_scene(args: argparse.Namespace) -> int:
    from .world.generate import make_scene
    from .world.noise import DepthNoise
    from .world.scene import SceneConfig

    cfg = SceneConfig(
        image_scale=args.scale,
        noise=DepthNoise(enabled=not args.no_noise),
        shadows=not args.no_shadows,
        depth_png=args.depth_png,
    )
    if args.distractors is not None:
        cfg = replace(cfg, distractors=(args.distractors, args.distractors))
    rig = load_rig(args.rig) if args.rig else load_rig()
    out = make_scene(args.category, args.seed, Path(args.out), cfg, rig)
    t = out.timing_s
    vis = ", ".join(f"{p} {out.scene.visibility.get(p, 0):.2f}" for p in out.scene.task_parts)
    print(
        f"{args.out}: {args.category} seed {args.seed}, {len(out.scene.distractors)} distractors, "
        f"parts visible {vis}; {t['total']:.2f} s (layout {t['layout']:.2f}, render {t['render']:.2f}, "
        f"noise {t['noise']:.2f}, write {t['write']:.2f})"
    )
    return 0


def _count(text: str) -> int:
    n = int(text)
    if not 0 <= n <= 8:
        raise argparse.ArgumentTypeError(f"{text} is not a distractor count in 0..8")
    return n


def _scale(text: str) -> float:
    x = float(text)
    if not 0.05 <= x <= 2.0:
        raise argparse.ArgumentTypeError(f"{text} is not an image scale in 0.05..2")
    return x


def build_parser() -> argparse.ArgumentParser:
    from .world.objects import CATEGORIES

    ap = argparse.ArgumentParser(prog="unidiffgrasp", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sc = sub.add_parser(
        "scene",
        help="render a synthetic RGB-D scene with ground truth",
        description="Render one synthetic scene (table, target object, distractors) as the binary's inputs "
        "(scene.ply, rgb.png, masks, task.json) plus ground truth in DIR/gt/.",
    )
    sc.add_argument("--category", required=True, choices=sorted(CATEGORIES), help="target object category")
    sc.add_argument("--seed", type=int, default=0, help="scene seed; same seed, same scene (default: 0)")
    sc.add_argument("--out", required=True, metavar="DIR", help="output folder (created; files in it are replaced)")
    sc.add_argument("--no-noise", action="store_true", help="no depth or colour noise")
    sc.add_argument(
        "--distractors",
        type=_count,
        default=None,
        metavar="N",
        help="exact distractor count (default: 0 to 3 at random)",
    )
    sc.add_argument("--scale", type=_scale, default=1.0, metavar="S", help="image scale, 1 = 1280x720 (default: 1)")
    sc.add_argument("--no-shadows", action="store_true", help="no cast shadows in rgb.png (faster)")
    sc.add_argument(
        "--depth-png",
        action="store_true",
        help="write the scene as depth.png (16-bit, 0.1 mm per count) instead of scene.ply: 0.8 MB, not 14",
    )
    sc.add_argument("--rig", default=None, help="rig description (default: models/baxter/rig.json)")
    sc.set_defaults(func=_cmd_scene)

    from energy_export.export import register as register_export
    from energy_export.train import register as register_train

    from .reasoning.frontend import register as register_reasoning
    from .world.dataset import register as register_dataset
    from .world.sheet import register as register_sheet

    register_reasoning(sub)
    register_dataset(sub)
    register_sheet(sub)
    register_train(sub)
    register_export(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (MessageError, ReasonerError, ValueError, OSError) as e:
        print(f"unidiffgrasp {args.command}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
