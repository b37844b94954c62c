"""What a reasoner decides, the one interface every reasoner offers, and the
checks an answer must pass against the knowledge base."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol

from ..messages import MODES
from .knowledge import CATEGORIES, canonical_category


class ReasonerError(RuntimeError):
    """A reasoner could not decide (no known object in the scene, VLM unreachable,
    refused, ...). The text is one line that says what went wrong."""


@dataclass
class Decision:
    """The semantic target of one instruction: the paper's {O, p*, Mode}.

    object: a knowledge-base category present in the scene ("pot").
    parts: its part(s) to grasp, named as the scene generator names them.
    mode: "single" | "dual".
    reason: one or two sentences: what matched and why this part and mode.
    score: the reasoner's confidence score (offline: cosine similarity of the
        best match plus cue bonuses; VLM: None, it gives none).
    unsure: True when the reasoner could not tell this choice well from the
        next best one (offline: margin below threshold) or had to guess.
    reasoner: "offline" or "vlm:<model>".
    """

    object: str
    parts: list[str]
    mode: str
    reason: str
    score: float | None = None
    unsure: bool = False
    reasoner: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class Reasoner(Protocol):
    """Maps an instruction (plus, optionally, the scene's RGB image) to a Decision.

    scene_objects: labels of the objects present ("mug", "box", ...); the
        decision's object is one of them. Empty: any category the knowledge
        base knows.
    """

    name: str

    def reason(self, instruction: str, image_path: Path | None, scene_objects: Sequence[str]) -> Decision: ...


def scene_categories(scene_objects: Sequence[str]) -> tuple[list[str], list[str]]:
    """Split scene labels into knowledge-base categories (canonical, in order, no repeats) and others.

    Empty input means "no scene given": all categories.
    """
    if not scene_objects:
        return list(CATEGORIES), []
    known: list[str] = []
    other: list[str] = []
    for label in scene_objects:
        c = canonical_category(label)
        if c is None:
            if label not in other:
                other.append(label)
        elif c not in known:
            known.append(c)
    return known, other


def check_decision(object_: Any, parts: Any, mode: Any, allowed: Sequence[str]) -> tuple[str, list[str], str]:
    """Validate a proposed {object, parts, mode} against the knowledge base and the scene.

    Returns the canonical (object, parts, mode); raises ValueError saying what is wrong
    (the text is fed back to a VLM on retry).
    """
    if not isinstance(object_, str) or not object_.strip():
        raise ValueError("'object' must be a non-empty string")
    obj = canonical_category(object_)
    if obj is None:
        raise ValueError(f"object '{object_}' is not a known category (known: {', '.join(allowed)})")
    if obj not in allowed:
        raise ValueError(f"object '{object_}' is not in the scene (scene objects: {', '.join(allowed)})")
    if not isinstance(parts, list) or not parts or not all(isinstance(p, str) for p in parts):
        raise ValueError("'parts' must be a non-empty list of part names")
    cat = CATEGORIES[obj]
    names = cat.part_names
    clean: list[str] = []
    for p in parts:
        q = p.strip().lower().replace(" ", "_")
        if q not in names:
            raise ValueError(f"'{p}' is not a part of the {obj} (its parts: {', '.join(names)})")
        if q not in clean:
            clean.append(q)
    if mode not in MODES:
        raise ValueError(f"mode '{mode}' is not 'single' or 'dual'")
    if mode == "dual" and not cat.dual_ok:
        raise ValueError(f"a {obj} is a one-arm object: mode must be 'single'")
    clean.sort(key=names.index)
    return obj, clean, mode


__all__ = ["Decision", "Reasoner", "ReasonerError", "check_decision", "scene_categories"]
