"""The affordance knowledge base: the paper's 11 categories, their parts (named
exactly as the scene generator names them), what each part is for, which part
to grasp for which use, and when a task needs two arms.

Both reasoners read it: the offline one matches an instruction against the
``Use.examples`` sentences with sentence embeddings; the VLM one is shown the
parts and their functions, and its answer is validated against ``CATEGORIES``.

Rules of thumb encoded here (the reason a use names the part it does):
- A tool is used by its handle; it is handed over by its working end so the
  person receives the handle (knife blade, screwdriver shaft, pliers jaws).
- Hot or full cookware (pan, kettle, pot) is held by its handle(s).
- Small objects (bottle ... kettle) are one-arm objects: a second gripper does
  not fit. Large ones (basin, keyboard, laptop, pot) are carried with two arms,
  each on its own region: the pot's two handles (a semantic split), else one
  part split into left and right halves (a geometric split, done by the binary).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from dataclasses import dataclass

SINGLE, DUAL = "single", "dual"


@dataclass(frozen=True)
class Part:
    """A functional part. ``terms``: words that name it in an instruction
    (lower case; a term may stand for several parts, see Category.part_terms).
    ``working``: the part that does the job (a blade cuts): "with the blade"
    names the tool's use, not where to hold it."""

    name: str
    function: str
    terms: tuple[str, ...] = ()
    working: bool = False


@dataclass(frozen=True)
class Use:
    """One way of using an object: the part(s) to grasp and the arm mode.

    ``examples``: short sentences a person might say for this use; the offline
    reasoner embeds them and matches instructions against them.
    ``on_request``: a grasp nobody would choose unprompted (a hot pot by its
    body): only taken when the instruction names the part.
    """

    name: str
    parts: tuple[str, ...]
    mode: str
    why: str
    examples: tuple[str, ...]
    on_request: bool = False


@dataclass(frozen=True)
class Category:
    name: str
    mode: str  # default arm mode of the category
    summary: str
    synonyms: tuple[str, ...]  # names of the object in an instruction or a label (besides ``name``)
    parts: tuple[Part, ...]
    uses: tuple[Use, ...]
    # Extra terms naming several parts at once (e.g. the pot's "handles").
    group_terms: tuple[tuple[str, tuple[str, ...]], ...] = ()
    dual_ok: bool = False  # may be grasped with two arms
    dual_parts: tuple[str, ...] = ()  # the parts a two-arm grasp takes when the use has one-arm parts only

    @property
    def part_names(self) -> list[str]:
        return [p.name for p in self.parts]

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(name)

    def part_terms(self) -> list[tuple[str, tuple[str, ...]]]:
        """(term, parts) pairs, longest term first, so "left handle" wins over "handle"."""
        pairs = [(t, (p.name,)) for p in self.parts for t in p.terms] + list(self.group_terms)
        return sorted(pairs, key=lambda tp: -len(tp[0]))

    @property
    def default_use(self) -> Use:
        return self.uses[0]


# ----------------------------------------------------------------------------- single-arm

BOTTLE = Category(
    name="bottle",
    mode=SINGLE,
    summary="a bottle of water or juice",
    synonyms=("water bottle", "bottle of water", "flask", "plastic bottle"),
    parts=(
        Part("body", "the wide main cylinder; hold it to pour, drink from or carry the bottle", ("body", "middle")),
        Part("neck", "the narrow part below the cap; hold it to carry, shake or swing the bottle", ("neck", "throat")),
        Part("cap", "the screw cap on top; hold and twist it to open or close the bottle", ("cap", "lid", "screw cap")),
    ),
    uses=(
        Use(
            "pour or drink",
            ("body",),
            SINGLE,
            "pouring and drinking need a firm hold on the bottle's body",
            (
                "pour some water from the bottle",
                "I want a drink of water",
                "pour water into the glass",
                "give me the water bottle",
                "pick up the bottle",
                "fill the glass with juice",
                "water the plants",
                "I need some water",
                "pass me something to drink",
                "bring me the bottle of juice",
            ),
        ),
        Use(
            "open or close",
            ("cap",),
            SINGLE,
            "the cap is twisted to open or close the bottle",
            (
                "open the bottle",
                "unscrew the cap of the bottle",
                "twist off the bottle cap",
                "close the bottle",
                "screw the cap back on",
                "take the lid off the bottle",
            ),
        ),
        Use(
            "carry by the neck",
            ("neck",),
            SINGLE,
            "the narrow neck is where a bottle is carried or shaken from",
            (
                "carry the bottle by its neck",
                "hold the bottle at the neck",
                "grab the bottle by the narrow part",
                "shake the bottle",
            ),
        ),
    ),
)

KNIFE = Category(
    name="knife",
    mode=SINGLE,
    summary="a kitchen knife",
    synonyms=("kitchen knife", "chef's knife", "bread knife", "cleaver", "paring knife"),
    parts=(
        Part(
            "blade",
            "the sharp cutting edge; held only to hand the knife over safely, handle first",
            ("blade", "cutting edge", "sharp edge", "sharp end", "sharp part", "edge"),
            working=True,
        ),
        Part("handle", "the grip; hold it to cut, slice, chop or spread", ("handle", "grip", "hilt", "haft")),
    ),
    uses=(
        Use(
            "cut",
            ("handle",),
            SINGLE,
            "a knife cuts with its blade, so it is held by the handle",
            (
                "cut the bread",
                "slice the vegetables",
                "chop the onions",
                "spread butter on the toast",
                "peel an apple",
                "carve the roast meat",
                "dice the tomatoes",
                "I want to make a sandwich",
                "cut the cake into pieces",
                "pick up the knife",
                "use the knife",
            ),
        ),
        Use(
            "hand over",
            ("blade",),
            SINGLE,
            "a knife is handed over by its blade so the person takes the handle",
            (
                "hand me the knife",
                "give the knife to me",
                "pass me the knife safely",
                "hand the knife over so I can take the handle",
                "can I have the knife",
            ),
        ),
    ),
)

SCREWDRIVER = Category(
    name="screwdriver",
    mode=SINGLE,
    summary="a screwdriver",
    synonyms=("screw driver", "phillips screwdriver", "flathead screwdriver", "flat-head screwdriver"),
    parts=(
        Part(
            "shaft",
            "the metal rod and tip that drives the screw; held only to hand the tool over",
            ("shaft", "tip", "metal rod", "metal part", "rod", "shank", "bit"),
            working=True,
        ),
        Part("handle", "the grip; hold it to turn screws", ("handle", "grip")),
    ),
    uses=(
        Use(
            "turn screws",
            ("handle",),
            SINGLE,
            "a screwdriver is turned by its handle",
            (
                "tighten this screw",
                "loosen the screw",
                "unscrew the screws of the panel",
                "assemble the furniture",
                "fix the loose cabinet hinge",
                "drive a screw into the wood",
                "open the battery cover",
                "take the back cover off the radio",
                "pick up the screwdriver",
                "use the screwdriver",
            ),
        ),
        Use(
            "hand over",
            ("shaft",),
            SINGLE,
            "a tool is handed over by its working end so the person takes the handle",
            (
                "hand me the screwdriver",
                "pass me the screwdriver",
                "give the screwdriver to me",
                "can I have the screwdriver",
                "hand the screwdriver over",
            ),
        ),
    ),
)

PAN = Category(
    name="pan",
    mode=SINGLE,
    summary="a frying pan",
    synonyms=("frying pan", "fry pan", "skillet", "wok", "griddle"),
    parts=(
        Part(
            "pan", "the flat cooking surface and its rim", ("rim", "edge", "cooking surface", "pan part", "flat part")
        ),
        Part("handle", "the long grip; hold it to cook, flip, move or serve (the pan may be hot)", ("handle", "grip")),
    ),
    uses=(
        Use(
            "cook",
            ("handle",),
            SINGLE,
            "a pan is hot when cooking: it is held by its handle",
            (
                "fry an egg",
                "cook an omelette",
                "make pancakes",
                "flip the pancake",
                "saute the vegetables",
                "stir-fry some noodles",
                "put the pan on the stove",
                "I want scrambled eggs for breakfast",
                "sear a steak",
                "fry some bacon",
                "pick up the frying pan",
            ),
        ),
        Use(
            "hold by the rim",
            ("pan",),
            SINGLE,
            "the pan's rim, when asked for",
            ("hold the pan by its rim", "grab the edge of the frying pan"),
            on_request=True,
        ),
    ),
)

MUG = Category(
    name="mug",
    mode=SINGLE,
    summary="a mug or cup with a handle",
    synonyms=("cup", "coffee cup", "coffee mug", "tea cup", "teacup", "tea mug"),
    parts=(
        Part("body", "the cup that holds the drink", ("body", "cup part", "outside", "side")),
        Part("handle", "the loop on the side; hold it to drink from or carry a (hot) mug", ("handle", "ear", "loop")),
    ),
    uses=(
        Use(
            "drink",
            ("handle",),
            SINGLE,
            "a mug (maybe hot) is held by its handle to drink from or carry it",
            (
                "I'm thirsty",
                "I want a cup of coffee",
                "I'd like some tea",
                "give me something to drink from",
                "pick up the mug",
                "bring me my coffee",
                "I need a hot drink",
                "take the cup to the sink",
                "put the mug in the dishwasher",
            ),
        ),
        Use(
            "hold the cup",
            ("body",),
            SINGLE,
            "the mug's body, when asked for",
            ("hold the mug by its body", "grab the cup itself, not the handle", "wrap your fingers around the cup"),
            on_request=True,
        ),
    ),
)

PLIERS = Category(
    name="pliers",
    mode=SINGLE,
    summary="a pair of pliers",
    synonyms=("pair of pliers", "pincers", "wire cutters", "needle-nose pliers", "plier"),
    parts=(
        Part(
            "jaws",
            "the gripping and cutting jaws; held only to hand the pliers over",
            ("jaws", "jaw", "nose", "tips", "head", "cutting jaws"),
            working=True,
        ),
        Part("handles", "the two grips squeezed to close the jaws", ("handles", "handle", "grips", "grip")),
    ),
    uses=(
        Use(
            "grip, bend or cut",
            ("handles",),
            SINGLE,
            "pliers are worked by squeezing their handles",
            (
                "bend the wire",
                "cut the wire",
                "pull out the nail",
                "grip the nut tightly",
                "twist the wires together",
                "crimp the connector",
                "hold the small part firmly",
                "straighten the bent pin",
                "pick up the pliers",
                "use the pliers",
            ),
        ),
        Use(
            "hand over",
            ("jaws",),
            SINGLE,
            "a tool is handed over by its working end so the person takes the handles",
            (
                "hand me the pliers",
                "pass me the pliers",
                "give the pliers to me",
                "can I have the pliers",
                "hand the pliers over",
            ),
        ),
    ),
)

KETTLE = Category(
    name="kettle",
    mode=SINGLE,
    summary="an electric or stove-top kettle",
    synonyms=("tea kettle", "teakettle", "electric kettle", "teapot", "water kettle"),
    parts=(
        Part("body", "the (hot) water vessel", ("body", "belly", "pot part")),
        Part("handle", "the grip on top or at the back; hold it to lift and pour", ("handle", "grip")),
        Part("spout", "the nozzle the water pours from", ("spout", "nozzle", "snout"), working=True),
    ),
    uses=(
        Use(
            "pour hot water",
            ("handle",),
            SINGLE,
            "a kettle holds hot water: it is lifted and tilted by its handle",
            (
                "pour hot water into the cup",
                "make a cup of tea",
                "boil some water",
                "I'd like a hot cup of tea",
                "fill my mug with hot water",
                "make instant noodles with hot water",
                "put the kettle on",
                "pick up the kettle",
                "brew some tea",
            ),
        ),
        Use(
            "hold by the spout",
            ("spout",),
            SINGLE,
            "the spout, when asked for",
            ("grab the kettle by its spout",),
            on_request=True,
        ),
        Use(
            "hold the body",
            ("body",),
            SINGLE,
            "the body, when asked for",
            ("hold the kettle by its body",),
            on_request=True,
        ),
    ),
)

# ----------------------------------------------------------------------------- dual-arm

BASIN = Category(
    name="basin",
    mode=DUAL,
    summary="a wide wash basin or tub",
    synonyms=("wash basin", "washbasin", "washbowl", "wash tub", "washtub", "tub", "basin of water", "bowl"),
    parts=(
        Part("body", "the bowl that holds the water", ("body", "bottom", "sides", "side", "base")),
        Part(
            "rim",
            "the rolled edge all round; two hands on opposite sides carry the basin level",
            ("rim", "edge", "edges", "lip", "brim"),
        ),
    ),
    uses=(
        Use(
            "carry",
            ("rim",),
            DUAL,
            "a wide basin (maybe full of water) is carried level with two hands on opposite sides of its rim",
            (
                "carry the basin",
                "lift the basin with both hands",
                "move the wash basin to the sink",
                "empty the water from the basin",
                "pour out the dirty water in the tub",
                "I want to wash my hands",
                "bring me the basin of water",
                "I'd like to soak my feet",
                "put the laundry tub on the floor",
                "pick up the basin",
            ),
        ),
        Use(
            "hold the body",
            ("body",),
            DUAL,
            "the basin's body, when asked for",
            ("hold the basin by its sides",),
            on_request=True,
        ),
    ),
    dual_ok=True,
    dual_parts=("rim",),
)

KEYBOARD = Category(
    name="keyboard",
    mode=DUAL,
    summary="a long computer keyboard",
    synonyms=("computer keyboard", "keyboard of the computer", "typing keyboard"),
    parts=(Part("body", "the whole long slab; hold it at both ends", ("body", "ends", "edges", "sides", "frame")),),
    uses=(
        Use(
            "carry",
            ("body",),
            DUAL,
            "a long keyboard is held level at both ends, one arm each (left and right halves)",
            (
                "move the keyboard",
                "lift the keyboard with both hands",
                "I want to type an email",
                "put the keyboard in front of the monitor",
                "bring me the keyboard so I can type",
                "clear the keyboard off the desk",
                "I need to write some code",
                "pick up the keyboard",
            ),
        ),
    ),
    dual_ok=True,
    dual_parts=("body",),
)

LAPTOP = Category(
    name="laptop",
    mode=DUAL,
    summary="an open laptop computer",
    synonyms=("notebook computer", "notebook", "laptop computer", "macbook", "computer"),
    parts=(
        Part(
            "base",
            "the bottom half with the keys; carry the laptop by it, both sides",
            ("base", "bottom half", "bottom", "keyboard part", "keyboard deck"),
        ),
        Part(
            "lid",
            "the screen half; lift or push it to open or close the laptop",
            ("lid", "screen", "display", "top half", "monitor"),
        ),
    ),
    uses=(
        Use(
            "carry",
            ("base",),
            DUAL,
            "a laptop is carried flat by its base, one hand on each side, never by the screen",
            (
                "carry the laptop with both hands",
                "move my laptop to the desk",
                "bring me the laptop",
                "I need to work on my computer",
                "pack the laptop into the bag",
                "put the notebook computer on the shelf",
                "I want to watch a movie on the laptop",
                "pick up the laptop",
            ),
        ),
        Use(
            "open or close",
            ("lid",),
            SINGLE,
            "opening or closing a laptop is one hand on its lid",
            ("open the laptop", "close the laptop lid", "flip up the laptop screen", "shut the laptop"),
        ),
    ),
    dual_ok=True,
    dual_parts=("base",),
)

POT = Category(
    name="pot",
    mode=DUAL,
    summary="a cooking pot with two side handles",
    synonyms=("cooking pot", "saucepan", "stockpot", "stock pot", "soup pot", "casserole", "dutch oven"),
    parts=(
        Part("body", "the vessel that holds the food", ("body", "pot itself")),
        Part("handle_left", "the side handle on the robot's left", ("left handle",)),
        Part("handle_right", "the side handle on the robot's right", ("right handle",)),
    ),
    uses=(
        Use(
            "cook or carry",
            ("handle_left", "handle_right"),
            DUAL,
            "a pot full of hot food is lifted level with two arms, one on each side handle",
            (
                "I'd like to stew some soup",
                "cook some soup",
                "boil the pasta",
                "make a beef stew",
                "carry the pot of soup to the table",
                "put the pot on the stove",
                "lift the pot with both hands",
                "drain the pasta water",
                "serve the stew",
                "I want to make chicken broth",
                "pick up the pot",
            ),
        ),
        Use(
            "hold the body",
            ("body",),
            DUAL,
            "the pot's body, when asked for",
            ("hold the pot by its body",),
            on_request=True,
        ),
    ),
    group_terms=(
        ("handles", ("handle_left", "handle_right")),
        ("handle", ("handle_left", "handle_right")),
        ("both handles", ("handle_left", "handle_right")),
        ("two handles", ("handle_left", "handle_right")),
        ("side handles", ("handle_left", "handle_right")),
        ("ears", ("handle_left", "handle_right")),
    ),
    dual_ok=True,
    dual_parts=("handle_left", "handle_right"),
)

CATEGORIES: dict[str, Category] = {
    c.name: c for c in (BOTTLE, KNIFE, SCREWDRIVER, PAN, MUG, PLIERS, KETTLE, BASIN, KEYBOARD, LAPTOP, POT)
}

# ----------------------------------------------------------------------------- text helpers


def normalise(text: str) -> str:
    """Lower case, straight quotes, single spaces: the form terms are matched in."""
    t = text.lower().replace("\u2019", "'").replace("\u2018", "'").replace("-", " ")
    return " ".join(re.findall(r"[a-z0-9']+", t))


@functools.lru_cache(maxsize=1024)
def term_pattern(term: str) -> re.Pattern[str]:
    """A term as whole words (plural 's' allowed), in normalised text."""
    words = normalise(term).split()
    return re.compile(r"\b" + r"\s".join(re.escape(w) for w in words) + r"(?:s|es)?\b")


def canonical_category(label: str) -> str | None:
    """The knowledge base's category for an object label ("Coffee Cup" -> "mug"), or None."""
    t = normalise(label)
    for c in CATEGORIES.values():
        if t == c.name or t == c.name + "s" or t in (normalise(s) for s in c.synonyms):
            return c.name
    return None


@functools.lru_cache(maxsize=1)
def object_terms() -> list[tuple[str, str]]:
    """(term, category) pairs of every name and synonym, longest first."""
    pairs = [(c.name, c.name) for c in CATEGORIES.values()]
    pairs += [(normalise(s), c.name) for c in CATEGORIES.values() for s in c.synonyms]
    return sorted(set(pairs), key=lambda tc: -len(tc[0]))


def describe(categories: Sequence[str]) -> str:
    """The knowledge base as text for a VLM prompt: each category, its parts and their functions, its mode."""
    lines = []
    for name in categories:
        c = CATEGORIES[name]
        arms = "two-arm object" if c.mode == DUAL else "one-arm object"
        lines.append(f"- {c.name} ({c.summary}; {arms}). Parts:")
        for p in c.parts:
            lines.append(f"    {p.name}: {p.function}")
        for u in c.uses:
            lines.append(f"    to {u.name}: grasp {', '.join(u.parts)} ({u.mode}-arm): {u.why}")
    return "\n".join(lines)


__all__ = [
    "CATEGORIES",
    "DUAL",
    "SINGLE",
    "Category",
    "Part",
    "Use",
    "canonical_category",
    "describe",
    "normalise",
    "object_terms",
    "term_pattern",
]
