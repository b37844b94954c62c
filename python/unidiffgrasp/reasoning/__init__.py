"""From a sentence to a task: the paper's {object, part(s), mode} = VLM(L, I).

- ``knowledge``: the affordance knowledge base (11 categories, parts, uses, arm modes).
- ``decision``: ``Decision``, the ``Reasoner`` interface, validation against the knowledge base.
- ``offline``: the default reasoner (knowledge base + sentence embeddings, no network).
- ``vlm``: an OpenAI-compatible chat-completions client (GPT-4o, Ollama, vLLM).
- ``frontend``: ``unidiffgrasp task`` and ``unidiffgrasp run``.
- ``evaluate``: accuracy of the offline reasoner on labelled instruction sets.
"""

from .decision import Decision, Reasoner, ReasonerError, check_decision, scene_categories
from .knowledge import CATEGORIES

__all__ = ["CATEGORIES", "Decision", "Reasoner", "ReasonerError", "check_decision", "scene_categories"]
