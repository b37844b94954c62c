"""Procedural object categories, one module each. A new category adds a
module defining ``CATEGORY`` (see ``base.Category``) and one line below."""

from __future__ import annotations

from . import basin, bottle, kettle, keyboard, knife, laptop, mug, pan, pliers, pot, screwdriver
from .base import Category, ObjectInstance
from .generic import DISTRACTOR_KINDS, GENERIC_KINDS, make_distractor, make_generic

SINGLE_ARM = (bottle, knife, screwdriver, pan, mug, pliers, kettle)
DUAL_ARM = (basin, keyboard, laptop, pot)

CATEGORIES: dict[str, Category] = {m.CATEGORY.name: m.CATEGORY for m in SINGLE_ARM + DUAL_ARM}


def get_category(name: str) -> Category:
    if name not in CATEGORIES:
        raise ValueError(f"unknown category '{name}' (known: {', '.join(sorted(CATEGORIES))})")
    return CATEGORIES[name]


__all__ = [
    "CATEGORIES",
    "DISTRACTOR_KINDS",
    "GENERIC_KINDS",
    "Category",
    "ObjectInstance",
    "get_category",
    "make_distractor",
    "make_generic",
]
