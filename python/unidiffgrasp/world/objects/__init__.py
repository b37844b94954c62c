"""Procedural object categories, one module each. A new category adds a
module defining ``CATEGORY`` (see ``base.Category``) and one line below."""

from __future__ import annotations

from . import mug, pot
from .base import Category, ObjectInstance
from .generic import make_distractor

CATEGORIES: dict[str, Category] = {c.name: c for c in (mug.CATEGORY, pot.CATEGORY)}


def get_category(name: str) -> Category:
    if name not in CATEGORIES:
        raise ValueError(f"unknown category '{name}' (known: {', '.join(sorted(CATEGORIES))})")
    return CATEGORIES[name]


__all__ = ["CATEGORIES", "Category", "ObjectInstance", "get_category", "make_distractor"]
