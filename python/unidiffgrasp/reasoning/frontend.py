"""``unidiffgrasp task`` and ``unidiffgrasp run``: from a sentence to task.json,
and from task.json through the C++ binary to a one-screen summary.

    unidiffgrasp task "I'd like to stew some soup" --scene demo/pot --out task.json
    unidiffgrasp run  "I'd like to stew some soup" --scene demo/pot

The scene's objects come from ``--objects`` labels, else from the scene
folder's ground truth (gt/gt.json, each object's ``category``), else all the
categories the knowledge base knows. With ``--scene DIR`` the task points at
that folder's files (scene.ply, object_mask.png, the mask(s) of the chosen
part(s)); without it, at the same file names beside task.json.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..messages import Camera, MessageError, Task, load_task, read_json, write_json_atomic
from .decision import Decision, Reasoner, ReasonerError
from .knowledge import CATEGORIES, canonical_category

REPO = Path(__file__).resolve().parents[3]
ENV_EXE = "UNIDIFF_GRASP_EXE"


# ----------------------------------------------------------------------------- scene folders


@dataclass
class SceneFolder:
    """What a scene folder (as ``unidiffgrasp scene`` writes it) offers a task.

    target: category of the object its object mask covers (None: unknown).
    mask_parts: the parts its ``part_mask.png`` covers (the scene's task parts).
    part_masks: single-part masks by part name (dual scenes: left/right files).
    objects: labels of all objects on the table (target first), from gt/gt.json.
    """

    dir: Path
    scene: Path
    object_mask: Path | None
    rgb: Path | None
    camera: Camera | None
    target: str | None = None
    depth_unit_m: float | None = None  # a depth.png scene's unit (from the folder's task.json)
    mask_parts: list[str] = field(default_factory=list)
    union_mask: Path | None = None
    part_masks: dict[str, Path] = field(default_factory=dict)
    objects: list[str] = field(default_factory=list)

    def masks_for(self, obj: str, parts: Sequence[str], mode: str) -> list[Path]:
        """The mask file(s) of the chosen part(s); MessageError naming the folder when it has none."""
        where = str(self.dir)
        if self.target is not None and obj != self.target:
            raise MessageError(
                where, f"its object mask is of the {self.target}, but the instruction asks for the {obj}"
            )
        if mode == "dual" and len(parts) == 2 and all(p in self.part_masks for p in parts):
            return [self.part_masks[p] for p in parts]
        if self.union_mask is not None and set(parts) == set(self.mask_parts):
            return [self.union_mask]
        if len(parts) == 1 and parts[0] in self.part_masks:
            return [self.part_masks[parts[0]]]
        have = ", ".join(self.mask_parts) if self.mask_parts else "none known"
        raise MessageError(
            where,
            f"no mask file for the {obj}'s {' + '.join(parts)} (its part masks cover: {have}); "
            f"render a scene with that part, or add part_mask_<part>.png",
        )


def read_scene_folder(path: Path | str) -> SceneFolder:
    d = Path(path)
    if not d.is_dir():
        raise MessageError(str(d), "scene folder not found")
    scene = d / "scene.ply"
    if not scene.is_file() and (d / "depth.png").is_file():
        scene = d / "depth.png"
    if not scene.is_file():
        raise MessageError(str(scene), "file not found (a scene folder holds scene.ply or depth.png, and its masks)")
    om = d / "object_mask.png"
    rgb = d / "rgb.png"
    folder = SceneFolder(d, scene, om if om.is_file() else None, rgb if rgb.is_file() else None, None)

    scene_task: Task | None = None
    if (d / "task.json").is_file():
        scene_task = load_task(d / "task.json")
        folder.camera = scene_task.camera
        folder.depth_unit_m = scene_task.depth_unit_m
        folder.target = canonical_category(scene_task.object) or scene_task.object
        folder.mask_parts = list(scene_task.parts)
    gt_path = d / "gt" / "gt.json"
    if gt_path.is_file():
        gt = read_json(gt_path)
        src = str(gt_path)
        if not isinstance(gt, dict) or not isinstance(gt.get("objects"), list):
            raise MessageError(src, "field 'objects' must be a list")
        for o in gt["objects"]:
            if not isinstance(o, dict) or not isinstance(o.get("category"), str):
                raise MessageError(src, "each object needs a string 'category'")
            if o.get("role") != "support":  # the target's stand is furniture, not something to hand over
                folder.objects.append(o["category"])
        if isinstance(gt.get("category"), str):
            folder.target = canonical_category(gt["category"]) or gt["category"]
        if isinstance(gt.get("task_parts"), list):
            folder.mask_parts = [str(p) for p in gt["task_parts"]]
        if folder.camera is None and isinstance(gt.get("camera"), dict):
            folder.camera = Camera.from_dict(gt["camera"], src)
    if (d / "part_mask.png").is_file():
        folder.union_mask = d / "part_mask.png"
    if len(folder.mask_parts) == 2:
        for side, p in zip(("left", "right"), folder.mask_parts, strict=True):
            f = d / f"part_mask_{side}.png"
            if f.is_file():
                folder.part_masks[p] = f
    if folder.target in CATEGORIES:
        for p in CATEGORIES[folder.target].part_names:
            f = d / f"part_mask_{p}.png"
            if f.is_file():
                folder.part_masks[p] = f
    if folder.union_mask is not None and len(folder.mask_parts) == 1:
        folder.part_masks.setdefault(folder.mask_parts[0], folder.union_mask)
    if scene_task is not None and folder.union_mask is None and len(scene_task.part_masks) == 1 and folder.mask_parts:
        folder.union_mask = scene_task.resolve(scene_task.part_masks[0])
    return folder


# ----------------------------------------------------------------------------- task


def _path_for(p: Path, task_dir: Path) -> str:
    """Relative to the task file's folder when inside it, else absolute."""
    p, task_dir = p.resolve(), task_dir.resolve()
    try:
        return str(p.relative_to(task_dir))
    except ValueError:
        return str(p)


def task_id(decision: Decision, instruction: str, scene: Path | None) -> str:
    h = hashlib.sha1(f"{instruction}\0{scene.resolve() if scene else ''}".encode()).hexdigest()[:8]
    return f"{decision.object}-{h}"


def build_task(
    decision: Decision, instruction: str, out: Path, folder: SceneFolder | None, id_: str | None = None
) -> Task:
    """A Task for ``decision``; its paths are relative to ``out``'s folder where they can be."""
    task_dir = out.parent if str(out.parent) else Path(".")
    if folder is not None:
        masks = folder.masks_for(decision.object, decision.parts, decision.mode)
        scene = _path_for(folder.scene, task_dir)
        object_mask = _path_for(folder.object_mask, task_dir) if folder.object_mask else None
        part_masks = [_path_for(m, task_dir) for m in masks]
        camera = folder.camera
        depth_scene = folder.scene.suffix == ".png"
        rgb = _path_for(folder.rgb, task_dir) if depth_scene and folder.rgb else None
        depth_unit = folder.depth_unit_m if depth_scene else None
    else:  # the file names of a scene folder, beside task.json
        scene, object_mask, camera, rgb, depth_unit = "scene.ply", "object_mask.png", None, None, None
        two = decision.mode == "dual" and len(decision.parts) == 2
        part_masks = ["part_mask_left.png", "part_mask_right.png"] if two else ["part_mask.png"]
    return Task(
        id=id_ or task_id(decision, instruction, folder.dir if folder else None),
        instruction=instruction,
        object=decision.object,
        parts=list(decision.parts),
        mode=decision.mode,
        scene=scene,
        part_masks=part_masks,
        object_mask=object_mask,
        camera=camera,
        rgb=rgb,
        depth_unit_m=depth_unit,
    )


def write_task(task: Task, decision: Decision, path: Path, extra: dict[str, Any] | None = None) -> None:
    """task.json (unidiffgrasp.task v1) plus a ``reasoning`` block the binary ignores; atomic."""
    task.validate(str(path))
    doc = task.to_dict()
    info = {k: v for k, v in decision.to_dict().items() if k not in ("object", "parts", "mode")}
    doc["reasoning"] = {**info, **(extra or {})}
    write_json_atomic(path, doc)
    task.base_dir = path.resolve().parent


# ----------------------------------------------------------------------------- reasoners


def make_reasoner(args: argparse.Namespace) -> Reasoner:
    if args.reasoner == "vlm":
        from .vlm import VLMConfig, VLMReasoner

        return VLMReasoner(
            VLMConfig(
                base_url=args.vlm_base_url,
                model=args.vlm_model,
                api_key=args.vlm_api_key,
                timeout_s=args.vlm_timeout,
                attempts=args.vlm_attempts,
            )
        )
    from .embedding import load_embedder
    from .offline import OfflineConfig, OfflineReasoner

    return OfflineReasoner(OfflineConfig(margin=args.margin, min_similarity=args.min_similarity), load_embedder())


def _objects(args: argparse.Namespace, folder: SceneFolder | None) -> tuple[list[str], str]:
    if args.objects:
        labels = [s.strip() for s in args.objects.split(",") if s.strip()]
        if not labels:
            raise ValueError("--objects names no object")
        return labels, "--objects"
    if folder is not None and folder.objects:
        return folder.objects, f"{folder.dir / 'gt' / 'gt.json'}"
    if folder is not None and folder.target:
        return [folder.target], f"{folder.dir / 'task.json'}"
    return [], "none given: any known category"


@dataclass
class TaskOutcome:
    task: Task
    decision: Decision
    path: Path
    objects: list[str]
    objects_from: str
    reason_ms: float
    load_ms: float


def make_task(args: argparse.Namespace, out: Path) -> TaskOutcome:
    if not out.parent.resolve().is_dir():
        raise MessageError(str(out), "output folder does not exist")
    folder = read_scene_folder(args.scene) if args.scene else None
    objects, objects_from = _objects(args, folder)
    image = Path(args.image) if args.image else (folder.rgb if folder and args.reasoner == "vlm" else None)
    if image is not None and not image.is_file():
        raise MessageError(str(image), "image not found")
    t0 = time.perf_counter()
    reasoner = make_reasoner(args)
    t1 = time.perf_counter()
    decision = reasoner.reason(args.instruction, image, objects)
    t2 = time.perf_counter()
    if args.fail_unsure and decision.unsure:
        raise ReasonerError(f"{reasoner.name}: unsure ({decision.reason})")
    task = build_task(decision, args.instruction, out, folder, args.id)
    reason_ms = (t2 - t1) * 1000.0
    extra = {"scene_objects": objects, "image": str(image) if image else None, "time_ms": round(reason_ms, 1)}
    write_task(task, decision, out, extra)
    return TaskOutcome(task, decision, out, objects, objects_from, reason_ms, (t1 - t0) * 1000.0)


def decision_line(d: Decision) -> str:
    arms = "two arms" if d.mode == "dual" else "one arm"
    conf = f"score {d.score:.2f}, " if d.score is not None else ""
    return (
        f"{d.object}: {' + '.join(d.parts)}, {d.mode} ({arms}); {d.reasoner}, {conf}{'UNSURE' if d.unsure else 'sure'}"
    )


def _cmd_task(args: argparse.Namespace) -> int:
    out = Path(args.out)
    res = make_task(args, out)
    print(f"{out}: {decision_line(res.decision)}")
    print(f"  why: {res.decision.reason}")
    return 0


# ----------------------------------------------------------------------------- run


def grasp_exe(explicit: str | None = None) -> Path:
    exe = Path(explicit or os.environ.get(ENV_EXE) or REPO / "build" / "unidiff_grasp")
    if not exe.is_file() or not os.access(exe, os.X_OK):
        raise MessageError(str(exe), f"grasp binary not found (build it with scripts/setup.sh, or set {ENV_EXE})")
    return exe


def _fmt_ms(ms: float) -> str:
    return f"{ms / 1000:.2f} s" if ms >= 1000 else f"{ms:.0f} ms"


FUNNEL_ORDER = ["object_points", "part_points", "samples", "on_part", "squeezed", "on_part_squeezed", "energy_ok", "collision_free",
                "ik_tried", "reachable", "pairs", "pairs_visited", "pairs_collision_free", "chosen"]


def summary(res: TaskOutcome, result: dict[str, Any], result_path: Path, render: Path, binary_ms: float) -> str:
    d = res.decision
    lines = [
        f"instruction  {res.task.instruction!r}",
        f"objects      {', '.join(res.objects) or '(any known)'}  [from {res.objects_from}]",
        f"decision     {decision_line(d)}",
        f"why          {d.reason}",
    ]
    status = result.get("status", "?")
    grasps = result.get("grasps") or []
    if status == "ok" and grasps:
        n = 2 if result.get("mode") == "dual" else 1
        lines.append(f"status       ok: {len(grasps)} grasp(s), selected:")
        for g in grasps[:n]:
            joints = g.get("joint_positions") or {}
            lines.append(
                f"             {g.get('arm', '?'):<5} energy {g.get('energy', float('nan')):.3f}, "
                f"width {g.get('width', float('nan')):.3f} m, part {g.get('part', '?')}, {len(joints)} joint angles"
            )
    elif status == "no_model":
        lines.append(f"status       no_model: NO GRASP PLANNED. {result.get('reason', '')}")
    else:
        lines.append(f"status       {status}: {result.get('reason', '')}")
    cand = result.get("candidates") or {}
    # In pipeline order (result.json's keys come sorted); dual-arm funnels ("left.samples", ...) get a line per arm.
    rank = {s: i for i, s in enumerate(FUNNEL_ORDER)}
    groups: dict[str, list[str]] = {}
    for k, v in sorted(cand.items(), key=lambda kv: rank.get(kv[0].rpartition(".")[2], len(rank))):
        arm, _, stage = k.rpartition(".")
        groups.setdefault(arm, []).append(f"{stage} {v}")
    for i, (arm, items) in enumerate(groups.items()):
        label = "candidates" if i == 0 else ""
        lines.append(f"{label:<12} " + (f"{arm}: " if arm else "") + ", ".join(items))
    sel = result.get("selection") or {}
    if "pair_distance_m" in sel:
        lines.append(f"pair         {1e3 * sel['pair_distance_m']:.0f} mm apart, force-closure epsilon "
                     f"{sel.get('pair_epsilon', float('nan')):.4f}")
    regions = (result.get("grounding") or {}).get("regions")
    if isinstance(regions, dict):
        lines.append("regions      " + ", ".join(f"{k} {v}" for k, v in regions.items()))
    stages = result.get("timing_ms") or {}
    top = sorted(stages.items(), key=lambda kv: -kv[1])[:4]
    lines.append(
        f"timing       reasoning {_fmt_ms(res.reason_ms)} (+ load {_fmt_ms(res.load_ms)}), binary {_fmt_ms(binary_ms)}"
        + (" (" + ", ".join(f"{k} {_fmt_ms(v)}" for k, v in top) + ")" if top else "")
    )
    lines.append(f"files        task   {res.path}")
    lines.append(f"             result {result_path}")
    lines.append(f"             render {render}" + ("" if render.is_file() else " (not written)"))
    return "\n".join(lines)


def _cmd_run(args: argparse.Namespace) -> int:
    exe = grasp_exe(args.exe)
    out_dir = Path(args.out) if args.out else None
    if out_dir is None:
        stem = Path(args.scene).resolve().name
        h = hashlib.sha1(args.instruction.encode()).hexdigest()[:6]
        out_dir = Path("out") / f"run-{stem}-{h}"
    out_dir.mkdir(parents=True, exist_ok=True)
    res = make_task(args, out_dir / "task.json")
    result_path, render = out_dir / "result.json", out_dir / "render.png"
    for stale in (result_path, render):
        if stale.exists():
            stale.unlink()
    cmd = [str(exe), "--task", str(res.path), "--out", str(result_path), "--render", str(render), "--quiet"]
    cmd += ["--seed", str(args.seed)]
    if args.samples is not None:
        cmd += ["--samples", str(args.samples)]
    if args.weights:
        cmd += ["--weights", args.weights]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        raise ReasonerError(f"{exe}: no result within {args.timeout:g} s") from None
    binary_ms = (time.perf_counter() - t0) * 1000.0
    if proc.returncode != 0:
        msg = (proc.stderr.strip().splitlines() or [f"exit code {proc.returncode}"])[-1]
        print(f"unidiffgrasp run: {exe.name}: {msg}", file=sys.stderr)
        print(f"unidiffgrasp run: the task is in {res.path}: {decision_line(res.decision)}", file=sys.stderr)
        return proc.returncode
    result = json.loads(result_path.read_text())
    print(summary(res, result, result_path, render, binary_ms))
    return 0


# ----------------------------------------------------------------------------- parser


def _positive(text: str) -> float:
    x = float(text)
    if not x > 0:
        raise argparse.ArgumentTypeError(f"{text} is not a positive number")
    return x


def _attempts(text: str) -> int:
    n = int(text)
    if not 1 <= n <= 10:
        raise argparse.ArgumentTypeError(f"{text} is not an attempt count in 1..10")
    return n


def _add_common(p: argparse.ArgumentParser) -> None:
    from .offline import OfflineConfig
    from .vlm import DEFAULT_MODEL, ENV_API_KEY, ENV_BASE_URL, ENV_MODEL, VLMConfig

    oc, vc = OfflineConfig(), VLMConfig()
    p.add_argument("instruction", help='what the person says, e.g. "I\'d like to stew some soup"')
    p.add_argument("--image", metavar="RGB", help="RGB image for the VLM (default with --scene: DIR/rgb.png)")
    p.add_argument(
        "--objects", metavar="A,B,...", help="labels of the objects in the scene (default: DIR/gt/gt.json's)"
    )
    p.add_argument("--reasoner", choices=("offline", "vlm"), default="offline", help="default: offline")
    p.add_argument("--id", help="task id (default: <object>-<hash of instruction and scene>)")
    p.add_argument(
        "--fail-unsure", action="store_true", help="exit 2 instead of writing a task the reasoner is unsure of"
    )
    g = p.add_argument_group("offline reasoner")
    g.add_argument(
        "--margin", type=float, default=oc.margin, help=f"unsure below this score gap to the next choice ({oc.margin})"
    )
    g.add_argument(
        "--min-similarity",
        type=float,
        default=oc.min_similarity,
        help=f"unsure below this cosine similarity when no object is named ({oc.min_similarity})",
    )
    g = p.add_argument_group("VLM reasoner (OpenAI-compatible chat completions)")
    g.add_argument("--vlm-base-url", help=f"server URL (default: ${ENV_BASE_URL}, else OpenAI's)")
    g.add_argument("--vlm-model", help=f"model name (default: ${ENV_MODEL}, else {DEFAULT_MODEL})")
    g.add_argument("--vlm-api-key", help=f"API key (default: ${ENV_API_KEY}; local servers need none)")
    g.add_argument(
        "--vlm-timeout", type=_positive, default=vc.timeout_s, metavar="S", help=f"s per request ({vc.timeout_s:g})"
    )
    g.add_argument(
        "--vlm-attempts",
        type=_attempts,
        default=vc.attempts,
        metavar="N",
        help=f"requests in all when answers are malformed ({vc.attempts})",
    )


def register(subparsers: Any) -> None:
    """Add the ``task`` and ``run`` subcommands to the ``unidiffgrasp`` parser."""
    t = subparsers.add_parser(
        "task",
        help="instruction (+ image, + object labels or a scene folder) -> task.json",
        description="Decide object, part(s) and arm mode for an instruction and write unidiffgrasp.task v1. "
        "With --scene DIR the task names DIR's scene.ply, object_mask.png and the chosen part's mask(s).",
    )
    _add_common(t)
    t.add_argument("--scene", metavar="DIR", help="scene folder (as `unidiffgrasp scene` writes it)")
    t.add_argument("--out", default="task.json", help="task file to write (default: task.json)")
    t.set_defaults(func=_cmd_task)

    r = subparsers.add_parser(
        "run",
        help="task, then the grasp binary, then a one-screen summary",
        description="Write the task for INSTRUCTION on the scene folder DIR, run unidiff_grasp on it "
        "(--task, --render) and print a summary: decision, status, timing, files.",
    )
    _add_common(r)
    r.add_argument("--scene", metavar="DIR", required=True, help="scene folder (as `unidiffgrasp scene` writes it)")
    r.add_argument("--out", metavar="DIR", help="folder for task.json, result.json, render.png (default: out/run-...)")
    r.add_argument("--exe", help=f"grasp binary (default: ${ENV_EXE}, else build/unidiff_grasp of the repository)")
    r.add_argument("--samples", type=int, help="diffusion samples per arm (the binary's default)")
    r.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    r.add_argument("--weights", help="exported energy weights file (the binary's default)")
    r.add_argument("--timeout", type=_positive, default=600.0, metavar="S", help="s to wait for the binary (600)")
    r.set_defaults(func=_cmd_run)


__all__ = ["SceneFolder", "build_task", "make_task", "read_scene_folder", "register", "summary", "write_task"]
