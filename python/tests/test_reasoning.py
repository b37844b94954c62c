"""The offline reasoner and the knowledge base (issue 8, item 1)."""

import time

import numpy as np
import pytest

from unidiffgrasp.reasoning import CATEGORIES, ReasonerError, check_decision
from unidiffgrasp.reasoning.embedding import load_embedder, model_dir
from unidiffgrasp.reasoning.knowledge import canonical_category
from unidiffgrasp.reasoning.offline import OfflineReasoner, read_cues
from unidiffgrasp.world.objects import CATEGORIES as WORLD_CATEGORIES

from paper_spec import PARTS  # noqa: E402
DUAL = {"basin", "keyboard", "laptop", "pot"}


@pytest.fixture(scope="session")
def offline():
    return OfflineReasoner()


def test_knowledge_base_has_the_papers_categories_parts_and_modes():
    assert {c: CATEGORIES[c].part_names for c in CATEGORIES} == PARTS
    for name, cat in CATEGORIES.items():
        assert cat.mode == ("dual" if name in DUAL else "single")
        assert cat.dual_ok == (name in DUAL)
        assert cat.default_use.mode == cat.mode and not cat.default_use.on_request
        for use in cat.uses:
            assert set(use.parts) <= set(cat.part_names), (name, use.name)
            assert use.examples and use.why
        for p in cat.parts:
            assert p.function


def test_knowledge_base_agrees_with_the_scene_generator(offline):
    """Every category the generator has: same part names, same mode, and its scenes'
    instruction leads the reasoner to exactly the parts its masks cover."""
    rng = np.random.default_rng(0)
    assert WORLD_CATEGORIES
    for name, gen in WORLD_CATEGORIES.items():
        kb = CATEGORIES[name]
        instance = gen.make(rng)
        assert sorted(set(instance.shape.part_names)) == sorted(kb.part_names), name
        assert gen.mode == kb.mode, name
        d = offline.reason(gen.instruction, None, [name, "box"])
        assert (d.object, d.parts, d.mode) == (name, list(gen.task_parts), gen.mode), (gen.instruction, d.reason)


def test_pots_dual_task_takes_both_handles(offline):
    d = offline.reason("I'd like to stew some soup", None, ["pot", "pan", "kettle", "box"])
    assert (d.object, d.parts, d.mode) == ("pot", ["handle_left", "handle_right"], "dual")
    assert not d.unsure


@pytest.mark.parametrize(
    "instruction, objects, want",
    [
        ("I'm thirsty", ["mug", "bottle", "knife"], ("mug", ["handle"], "single")),
        ("tighten this screw", ["screwdriver", "pliers", "knife"], ("screwdriver", ["handle"], "single")),
        ("carry the laptop with both hands", ["laptop", "keyboard", "mug"], ("laptop", ["base"], "dual")),
        ("pour me some water", ["bottle", "mug", "box"], ("bottle", ["body"], "single")),
        ("pour me some water", ["kettle", "knife"], ("kettle", ["handle"], "single")),
    ],
)
def test_the_issues_examples(offline, instruction, objects, want):
    d = offline.reason(instruction, None, objects)
    assert (d.object, d.parts, d.mode) == want, d.reason


def test_choice_is_restricted_to_the_scene(offline):
    assert offline.reason("I'm thirsty", None, ["mug", "knife"]).object == "mug"
    d = offline.reason("I'm thirsty", None, ["bottle", "knife", "box"])
    assert d.object == "bottle" and d.parts == ["body"]
    d = offline.reason("Coffee time!", None, ["Coffee Cup", "cylinder"])  # labels are normalised
    assert d.object == "mug"


def test_explicit_part_and_negation_and_tool_use(offline):
    d = offline.reason("Pick up the mug by its body", None, ["mug"])
    assert d.parts == ["body"] and "names 'body'" in d.reason
    assert offline.reason("Chop the carrots, but don't hold it by the blade", None, ["knife"]).parts == ["handle"]
    assert offline.reason("Cut the rope with the blade", None, ["knife", "box"]).parts == ["handle"]
    assert offline.reason("Hand me the knife", None, ["knife", "mug"]).parts == ["blade"]


def test_arm_cues(offline):
    d = offline.reason("Pick up the pot by its left handle", None, ["pot"])
    assert (d.parts, d.mode) == (["handle_left"], "single")
    d = offline.reason("Lift the pot with one hand", None, ["pot"])
    assert d.mode == "single" and d.parts == ["handle_left", "handle_right"]
    d = offline.reason("Hold the bottle with both hands", None, ["bottle"])
    assert d.mode == "single" and "one-arm object" in d.reason
    d = offline.reason("Open the laptop", None, ["laptop"])
    assert (d.parts, d.mode) == (["lid"], "single")


def test_explains_and_says_when_unsure(offline):
    d = offline.reason("Pick it up", None, ["mug", "bottle"])
    assert d.unsure and "Unsure: margin" in d.reason  # which one? a coin toss, and it says so
    d = offline.reason("Hello there", None, ["mug", "bottle"])
    assert d.unsure and "weak match" in d.reason
    d = offline.reason("Hand me the kettle", None, ["mug", "box"])
    assert d.unsure and "kettle" in d.reason and "not in the scene" in d.reason
    d = offline.reason("Slice the bread", None, ["knife", "mug", "box"])
    assert not d.unsure and isinstance(d.score, float)
    assert "closest to" in d.reason and "cosine" in d.reason and "Next:" in d.reason and "box" in d.reason


def test_fails_clearly_without_a_known_object_or_instruction(offline):
    with pytest.raises(ReasonerError, match="none of the scene objects"):
        offline.reason("pick it up", None, ["box", "sphere"])
    with pytest.raises(ReasonerError, match="empty"):
        offline.reason("  ", None, ["mug"])


def test_no_scene_objects_means_any_category(offline):
    d = offline.reason("Fry an egg for me", None, [])
    assert d.object == "pan"


def test_one_decision_is_fast(offline):
    offline.reason("Make me a cup of tea", None, ["kettle", "mug"])
    t0 = time.perf_counter()
    for _ in range(5):
        offline.reason("Make me a cup of tea", None, ["kettle", "mug", "box"])
    ms = (time.perf_counter() - t0) / 5 * 1000
    print(f"offline decision: {ms:.1f} ms")
    assert ms < 1000


def test_model_comes_from_the_wheel():
    assert (model_dir() / "model.safetensors").is_file()
    e = load_embedder().encode(["a mug", "a cup", "a screwdriver"])
    assert e.shape == (3, 384)
    assert np.allclose(np.linalg.norm(e, axis=1), 1, atol=1e-4)
    assert e[0] @ e[1] > e[0] @ e[2]


def test_cues():
    c = read_cues("Grab the saucepan by both handles, never the body, with two hands")
    assert c.named == {"pot": "saucepan"}
    assert c.named_parts("pot") == ["handle_left", "handle_right"]
    assert c.ruled_out["pot"] == {"body"}
    assert c.arms == "dual"


def test_check_decision():
    assert check_decision("Pot", ["handle_right", "handle_left"], "dual", ["pot"]) == (
        "pot",
        ["handle_left", "handle_right"],
        "dual",
    )
    assert canonical_category("frying pan") == "pan"
    for bad, what in [
        (("kettle", ["handle"], "single", ["mug"]), "not in the scene"),
        (("mug", ["spout"], "single", ["mug"]), "not a part of the mug"),
        (("mug", [], "single", ["mug"]), "non-empty list"),
        (("mug", ["handle"], "both", ["mug"]), "mode"),
        (("mug", ["handle"], "dual", ["mug"]), "one-arm object"),
        (("unicorn", ["horn"], "single", ["mug"]), "not a known category"),
    ]:
        with pytest.raises(ValueError, match=what):
            check_decision(*bad)
