"""The VLM reasoner: any OpenAI-compatible chat-completions server (GPT-4o,
Ollama, vLLM, llama.cpp) reads the instruction and the RGB image and answers
{object, parts, mode, reason} (the paper's {O, p*, Mode} = VLM(L, I)).

- Asks for the answer under a JSON schema (``response_format`` json_schema);
  a server that rejects that option is asked again without it, and JSON is
  then parsed out of the text (code fences and prose around it allowed).
- Validates the answer against the knowledge base and the scene (the object
  is one of the scene's, the parts are that object's, the mode is single or
  dual and possible for it); a malformed or invalid answer is sent back with
  what is wrong, at most ``attempts`` requests in all.
- Fails with a one-line ReasonerError on no connection, a timeout, a 401/403,
  a missing model, a rate limit, a server error or a refusal. The client's
  own retries are off: a call costs at most ``attempts`` x ``timeout_s``.

Configuration: flags, else the environment: UNIDIFFGRASP_VLM_BASE_URL (default
OpenAI's), UNIDIFFGRASP_VLM_MODEL (default gpt-4o), OPENAI_API_KEY (local
servers take any key).
"""

from __future__ import annotations

import base64
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .decision import Decision, ReasonerError, check_decision, scene_categories
from .knowledge import CATEGORIES, describe

DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_MODEL = "gpt-4o"
ENV_BASE_URL = "UNIDIFFGRASP_VLM_BASE_URL"
ENV_MODEL = "UNIDIFFGRASP_VLM_MODEL"
ENV_API_KEY = "OPENAI_API_KEY"


@dataclass(frozen=True)
class VLMConfig:
    """Where the VLM is and how long to wait for it. None = from the environment, then the default."""

    base_url: str | None = None  # e.g. http://localhost:11434/v1 (Ollama), http://localhost:8000/v1 (vLLM)
    model: str | None = None
    api_key: str | None = None
    timeout_s: float = 60.0  # per request
    attempts: int = 3  # requests in all when answers are malformed or invalid
    temperature: float = 0.0
    max_tokens: int = 400
    image_max_side: int = 1280  # px; a larger image is scaled down before sending (0 = send as is)

    def resolved(self) -> tuple[str, str, str]:
        base = self.base_url or os.environ.get(ENV_BASE_URL) or DEFAULT_BASE_URL
        model = self.model or os.environ.get(ENV_MODEL) or DEFAULT_MODEL
        key = self.api_key or os.environ.get(ENV_API_KEY)
        if not key:
            if base.rstrip("/") == DEFAULT_BASE_URL:
                raise ReasonerError(f"vlm: no API key for {base}: set {ENV_API_KEY} or pass --vlm-api-key")
            key = "none"  # local servers ignore it, the client needs one
        return base, model, key


def _one_line(text: str, limit: int = 300) -> str:
    t = " ".join(str(text).split())
    return t if len(t) <= limit else t[: limit - 3] + "..."


def image_data_url(path: Path, max_side: int = 1280) -> str:
    """The image as a base64 data URL (PNG as is, or JPEG when it had to be scaled down)."""
    path = Path(path)
    if not path.is_file():
        raise ReasonerError(f"{path}: image not found")
    data = path.read_bytes()
    mime = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".webp": "image/webp"}.get(
        path.suffix.lower()
    )
    import cv2
    import numpy as np

    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if img is None:
        raise ReasonerError(f"{path}: not a readable image")
    h, w = img.shape[:2]
    if mime is None or (max_side and max(h, w) > max_side):
        s = min(1.0, max_side / max(h, w)) if max_side else 1.0
        if s < 1.0:
            img = cv2.resize(img, (round(w * s), round(h * s)), interpolation=cv2.INTER_AREA)
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 90])
        if not ok:
            raise ReasonerError(f"{path}: cannot encode the image")
        data, mime = buf.tobytes(), "image/jpeg"
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def answer_schema(objects: Sequence[str]) -> dict[str, Any]:
    parts = sorted({p for o in objects for p in CATEGORIES[o].part_names})
    return {
        "type": "object",
        "properties": {
            "object": {"type": "string", "enum": list(objects)},
            "parts": {"type": "array", "items": {"type": "string", "enum": parts}},
            "mode": {"type": "string", "enum": ["single", "dual"]},
            "reason": {"type": "string"},
        },
        "required": ["object", "parts", "mode", "reason"],
        "additionalProperties": False,
    }


def system_prompt(objects: Sequence[str], others: Sequence[str]) -> str:
    extra = f" Other things on the table (not graspable targets): {', '.join(others)}." if others else ""
    return (
        "You are the task reasoner of a dual-arm robot (Baxter, parallel-jaw grippers) looking at a table. "
        "From the person's instruction and the picture, decide which object to grasp, which of its parts to "
        "grasp, and whether one arm (single) or two arms (dual) are needed. Infer implicit wishes "
        '("I\'m thirsty" means a drink). '
        f"Objects you may choose: {', '.join(objects)}.{extra}\n"
        f"What you know about them:\n{describe(objects)}\n"
        'Answer with one JSON object and nothing else: {"object": "<one of the objects>", '
        '"parts": ["<part names of that object, exactly as listed>"], "mode": "single" or "dual", '
        '"reason": "<one sentence>"}. For a two-arm grasp of the pot name both handles.'
    )


_FENCE = re.compile(r"```(?:json)?\s*(.*?)```", re.S)
_REFUSAL = re.compile(
    r"^\s*(i'?m sorry|i am sorry|sorry,|i can(no|')t|i cannot|i won'?t|i'?m unable|i am unable)", re.I
)


def parse_json_answer(text: str) -> dict[str, Any]:
    """The first JSON object in a model's text (whole text, a code fence, or embedded in prose)."""
    candidates = [text] + _FENCE.findall(text)
    for c in candidates:
        try:
            doc = json.loads(c)
            if isinstance(doc, dict):
                return doc
        except json.JSONDecodeError:
            pass
    dec = json.JSONDecoder()
    for i, ch in enumerate(text):
        if ch == "{":
            try:
                doc, _ = dec.raw_decode(text[i:])
            except json.JSONDecodeError:
                continue
            if isinstance(doc, dict):
                return doc
    raise ValueError("the answer holds no JSON object")


class VLMReasoner:
    """OpenAI-compatible chat-completions client; see the module doc."""

    def __init__(self, config: VLMConfig | None = None) -> None:
        self.config = config or VLMConfig()
        self.base_url, self.model, api_key = self.config.resolved()
        self.name = f"vlm:{self.model}"
        if self.config.attempts < 1:
            raise ReasonerError("vlm: attempts must be at least 1")
        try:
            import openai
        except ImportError:
            raise ReasonerError("vlm: the openai package is not installed (pip install openai)") from None
        self._openai = openai
        self._client = openai.OpenAI(
            base_url=self.base_url, api_key=api_key, timeout=self.config.timeout_s, max_retries=0
        )

    def _where(self) -> str:
        return f"vlm {self.model} at {self.base_url}"

    def _request(self, messages: list[dict[str, Any]], schema: dict[str, Any] | None) -> Any:
        oa = self._openai
        kwargs: dict[str, Any] = {
            "model": self.model,
            "messages": messages,
            "temperature": self.config.temperature,
            "max_tokens": self.config.max_tokens,
        }
        if schema is not None:
            kwargs["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": "grasp_target", "strict": True, "schema": schema},
            }
        w = self._where()
        try:
            return self._client.chat.completions.create(**kwargs)
        except oa.APITimeoutError:
            raise ReasonerError(f"{w}: no answer within {self.config.timeout_s:g} s (timeout)") from None
        except oa.APIConnectionError as e:
            cause = e.__cause__ or e
            raise ReasonerError(f"{w}: cannot connect ({_one_line(cause, 160)})") from None
        except oa.AuthenticationError as e:
            raise ReasonerError(
                f"{w}: authentication failed (401: {_one_line(_api_message(e), 160)}); check {ENV_API_KEY}"
            ) from None
        except oa.PermissionDeniedError as e:
            raise ReasonerError(f"{w}: permission denied (403: {_one_line(_api_message(e), 160)})") from None
        except oa.NotFoundError as e:
            raise ReasonerError(
                f"{w}: not found (404: {_one_line(_api_message(e), 160)}); check the base URL and the model name"
            ) from None
        except oa.RateLimitError as e:
            raise ReasonerError(f"{w}: rate limited (429: {_one_line(_api_message(e), 160)})") from None
        except oa.BadRequestError:
            raise
        except oa.APIStatusError as e:
            raise ReasonerError(f"{w}: server error {e.status_code} ({_one_line(_api_message(e), 160)})") from None

    def reason(self, instruction: str, image_path: Path | None = None, scene_objects: Sequence[str] = ()) -> Decision:
        if not instruction or not instruction.strip():
            raise ReasonerError("vlm: the instruction is empty")
        allowed, others = scene_categories(scene_objects)
        if not allowed:
            raise ReasonerError(
                f"vlm: none of the scene objects ({', '.join(others)}) is a category the knowledge base knows"
            )
        content: list[dict[str, Any]] = [{"type": "text", "text": f"Instruction: {instruction}"}]
        if image_path is not None:
            url = image_data_url(Path(image_path), self.config.image_max_side)
            content.append({"type": "image_url", "image_url": {"url": url}})
        messages: list[dict[str, Any]] = [
            {"role": "system", "content": system_prompt(allowed, others)},
            {"role": "user", "content": content},
        ]
        schema: dict[str, Any] | None = answer_schema(allowed)
        w = self._where()
        last = ""
        attempts = self.config.attempts
        request = 0
        fell_back = False
        while request < attempts:
            request += 1
            try:
                resp = self._request(messages, schema)
            except self._openai.BadRequestError as e:
                text = _api_message(e)
                if (
                    schema is not None
                    and not fell_back
                    and re.search(r"response_format|json_schema|schema", text, re.I)
                ):
                    schema, fell_back = None, True  # a server without structured outputs: parse the text
                    request -= 1  # the rejected request does not count as an answer
                    continue
                raise ReasonerError(f"{w}: request rejected (400: {_one_line(text, 200)})") from None
            choice = resp.choices[0] if getattr(resp, "choices", None) else None
            if choice is None:
                last = "the response has no choices"
                messages.append({"role": "user", "content": "Answer with the JSON object only."})
                continue
            msg = choice.message
            refusal = getattr(msg, "refusal", None)
            if refusal:
                raise ReasonerError(f"{w}: refused: {_one_line(refusal, 200)}")
            if choice.finish_reason == "content_filter":
                raise ReasonerError(f"{w}: refused (content filter)")
            text = msg.content or ""
            if _REFUSAL.match(text) and "{" not in text:
                raise ReasonerError(f"{w}: refused: {_one_line(text, 200)}")
            try:
                doc = parse_json_answer(text)
                obj, parts, mode = check_decision(doc.get("object"), doc.get("parts"), doc.get("mode"), allowed)
                reason = doc.get("reason", "")
                if not isinstance(reason, str):
                    raise ValueError("'reason' must be a string")
            except ValueError as e:
                last = f"{e} (answer: {_one_line(text, 120)!r})"
                messages.append({"role": "assistant", "content": text})
                messages.append(
                    {
                        "role": "user",
                        "content": f"That answer is not valid: {e}. Answer again with only the JSON object "
                        '{"object", "parts", "mode", "reason"}, using the names exactly as listed.',
                    }
                )
                continue
            return Decision(
                object=obj,
                parts=parts,
                mode=mode,
                reason=_one_line(reason or "(the VLM gave no reason)", 400),
                score=None,
                unsure=False,
                reasoner=self.name,
            )
        raise ReasonerError(f"{w}: no valid answer in {attempts} request(s); last: {last}")


def _api_message(e: Any) -> str:
    body = getattr(e, "body", None)
    if isinstance(body, dict):
        err = body.get("error", body)
        if isinstance(err, dict) and err.get("message"):
            return str(err["message"])
        if isinstance(err, str):
            return err
    return str(getattr(e, "message", e))


__all__ = [
    "DEFAULT_BASE_URL",
    "DEFAULT_MODEL",
    "VLMConfig",
    "VLMReasoner",
    "answer_schema",
    "image_data_url",
    "parse_json_answer",
    "system_prompt",
]
