"""The VLM reasoner against a local server speaking the OpenAI chat-completions
wire protocol (http.server on 127.0.0.1 in a thread): a good answer, malformed
JSON then a good one, an invalid answer, a server without structured outputs,
a refusal, a timeout, a 401, a closed port."""

import base64
import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import cv2
import numpy as np
import pytest

from unidiffgrasp import cli
from unidiffgrasp.messages import load_task
from unidiffgrasp.reasoning import ReasonerError
from unidiffgrasp.reasoning.vlm import VLMConfig, VLMReasoner, parse_json_answer

GOOD_POT = {"object": "pot", "parts": ["handle_left", "handle_right"], "mode": "dual", "reason": "soup: the pot"}


def completion(content, refusal=None, finish="stop", model="test-model"):
    return {
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": model,
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": content, "refusal": refusal},
                "logprobs": None,
                "finish_reason": finish,
            }
        ],
        "usage": {"prompt_tokens": 100, "completion_tokens": 20, "total_tokens": 120},
    }


def api_error(message, type_="invalid_request_error", code=None, param=None):
    return {"error": {"message": message, "type": type_, "param": param, "code": code}}


class FakeVLM:
    """Answers POST /v1/chat/completions from a script: a list of (status, body, delay_s)."""

    def __init__(self):
        self.script = []
        self.requests = []
        scripted = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):
                n = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(n) or b"{}")
                scripted.requests.append(
                    {"path": self.path, "headers": {k.lower(): v for k, v in self.headers.items()}, "body": body}
                )
                status, doc, delay = scripted.script.pop(0) if scripted.script else (500, api_error("script ran out"), 0)
                if delay:
                    time.sleep(delay)
                data = json.dumps(doc).encode()
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (timeout test)

            def log_message(self, *args):
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.server.daemon_threads = True
        self.server.block_on_close = False
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()

    def answer(self, content, **kw):
        self.script.append((200, completion(content, **kw), 0))

    def close(self):
        self.server.shutdown()
        self.server.server_close()


@pytest.fixture
def vlm_server():
    s = FakeVLM()
    yield s
    s.close()


def reasoner(server, **kw):
    cfg = dict(base_url=server.url, model="test-model", api_key="test-key", timeout_s=5.0)
    cfg.update(kw)
    return VLMReasoner(VLMConfig(**cfg))


@pytest.fixture
def rgb(tmp_path):
    path = tmp_path / "rgb.png"
    img = np.zeros((48, 64, 3), np.uint8)
    img[10:30, 20:40] = (40, 90, 200)
    cv2.imwrite(str(path), img)
    return path


def test_good_answer_with_image_and_schema(vlm_server, rgb):
    vlm_server.answer(json.dumps(GOOD_POT))
    d = reasoner(vlm_server).reason("I'd like to stew some soup", rgb, ["pot", "box", "mug"])
    assert (d.object, d.parts, d.mode) == ("pot", ["handle_left", "handle_right"], "dual")
    assert d.reason == "soup: the pot" and d.reasoner == "vlm:test-model" and not d.unsure
    (req,) = vlm_server.requests
    assert req["path"] == "/v1/chat/completions"
    assert req["headers"]["authorization"] == "Bearer test-key"
    body = req["body"]
    assert body["model"] == "test-model"
    fmt = body["response_format"]
    assert fmt["type"] == "json_schema" and fmt["json_schema"]["strict"] is True
    schema = fmt["json_schema"]["schema"]
    assert schema["properties"]["object"]["enum"] == ["pot", "mug"]  # scene objects it knows; box is not
    assert set(schema["required"]) == {"object", "parts", "mode", "reason"}
    system, user = body["messages"]
    assert system["role"] == "system" and "handle_left" in system["content"] and "box" in system["content"]
    text, image = user["content"]
    assert text == {"type": "text", "text": "Instruction: I'd like to stew some soup"}
    url = image["image_url"]["url"]
    assert url.startswith("data:image/png;base64,")
    assert base64.b64decode(url.split(",", 1)[1]) == rgb.read_bytes()


def test_malformed_json_is_retried(vlm_server):
    vlm_server.answer('{"object": "pot", "parts": ["handle_left", ')  # cut off
    vlm_server.answer(json.dumps(GOOD_POT))
    d = reasoner(vlm_server).reason("Lift the pot", None, ["pot"])
    assert d.object == "pot" and d.mode == "dual"
    assert len(vlm_server.requests) == 2
    retry = vlm_server.requests[1]["body"]["messages"]
    assert retry[-2]["role"] == "assistant" and retry[-1]["role"] == "user"
    assert "not valid" in retry[-1]["content"] and "no JSON object" in retry[-1]["content"]


def test_invalid_answer_is_sent_back_with_what_is_wrong(vlm_server):
    vlm_server.answer(json.dumps({"object": "pot", "parts": ["handle"], "mode": "dual", "reason": "x"}))
    vlm_server.answer(json.dumps({"object": "kettle", "parts": ["handle"], "mode": "single", "reason": "x"}))
    vlm_server.answer(json.dumps(GOOD_POT))
    d = reasoner(vlm_server).reason("Lift the pot", None, ["pot", "mug"])
    assert d.parts == ["handle_left", "handle_right"]
    msgs = vlm_server.requests[2]["body"]["messages"]
    feedback = [m["content"] for m in msgs if m["role"] == "user" and isinstance(m["content"], str)]
    assert "'handle' is not a part of the pot" in feedback[0]
    assert "not in the scene" in feedback[1]


def test_gives_up_after_bounded_attempts(vlm_server):
    for _ in range(5):
        vlm_server.answer("The pot, I think.")
    with pytest.raises(ReasonerError) as e:
        reasoner(vlm_server, attempts=3).reason("Lift the pot", None, ["pot"])
    assert "no valid answer in 3 request(s)" in str(e.value) and "\n" not in str(e.value)
    assert len(vlm_server.requests) == 3


def test_server_without_structured_outputs(vlm_server):
    vlm_server.script.append(
        (400, api_error("response_format 'json_schema' is not supported", param="response_format"), 0)
    )
    vlm_server.answer(
        'Sure! Here it is:\n```json\n{"object": "mug", "parts": ["handle"], "mode": "single", "reason": "a drink"}\n```'
    )
    d = reasoner(vlm_server).reason("I'm thirsty", None, ["mug", "knife"])
    assert (d.object, d.parts, d.mode) == ("mug", ["handle"], "single")
    first, second = (r["body"] for r in vlm_server.requests)
    assert "response_format" in first and "response_format" not in second


def test_refusal(vlm_server):
    vlm_server.answer(None, refusal="I'm sorry, I can't assist with that request.")
    with pytest.raises(ReasonerError, match="refused: I'm sorry") as e:
        reasoner(vlm_server).reason("Hand me the knife", None, ["knife"])
    assert "\n" not in str(e.value)
    assert len(vlm_server.requests) == 1  # a refusal is not retried


def test_refusal_in_plain_text(vlm_server):
    vlm_server.answer("I'm sorry, but I cannot help with handling knives.")
    with pytest.raises(ReasonerError, match="refused"):
        reasoner(vlm_server).reason("Hand me the knife", None, ["knife"])
    assert len(vlm_server.requests) == 1


def test_timeout(vlm_server):
    vlm_server.script.append((200, completion(json.dumps(GOOD_POT)), 1.5))
    t0 = time.perf_counter()
    with pytest.raises(ReasonerError, match=r"no answer within 0.3 s \(timeout\)"):
        reasoner(vlm_server, timeout_s=0.3).reason("Lift the pot", None, ["pot"])
    assert time.perf_counter() - t0 < 1.4  # no silent client retries
    assert len(vlm_server.requests) == 1


def test_401(vlm_server):
    vlm_server.script.append((401, api_error("Incorrect API key provided: test-key.", code="invalid_api_key"), 0))
    with pytest.raises(ReasonerError, match=r"authentication failed \(401: Incorrect API key") as e:
        reasoner(vlm_server).reason("Lift the pot", None, ["pot"])
    assert "OPENAI_API_KEY" in str(e.value) and "\n" not in str(e.value)
    assert len(vlm_server.requests) == 1


def test_server_error_and_no_server():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    r = VLMReasoner(VLMConfig(base_url=f"http://127.0.0.1:{port}/v1", model="m", api_key="k", timeout_s=2))
    with pytest.raises(ReasonerError, match="cannot connect"):
        r.reason("Lift the pot", None, ["pot"])


def test_no_key_for_openai_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("UNIDIFFGRASP_VLM_BASE_URL", raising=False)
    with pytest.raises(ReasonerError, match="no API key"):
        VLMReasoner(VLMConfig())


def test_config_from_environment(vlm_server, monkeypatch):
    monkeypatch.setenv("UNIDIFFGRASP_VLM_BASE_URL", vlm_server.url)
    monkeypatch.setenv("UNIDIFFGRASP_VLM_MODEL", "env-model")
    monkeypatch.setenv("OPENAI_API_KEY", "env-key")
    vlm_server.answer(json.dumps(GOOD_POT))
    d = VLMReasoner(VLMConfig(timeout_s=5)).reason("Lift the pot", None, ["pot"])
    assert d.reasoner == "vlm:env-model"
    req = vlm_server.requests[0]
    assert req["body"]["model"] == "env-model" and req["headers"]["authorization"] == "Bearer env-key"


def test_parse_json_answer():
    assert parse_json_answer('{"a": 1}') == {"a": 1}
    assert parse_json_answer('Answer: {"a": {"b": 2}} done') == {"a": {"b": 2}}
    assert parse_json_answer('```json\n{"a": 1}\n```') == {"a": 1}
    with pytest.raises(ValueError):
        parse_json_answer("no json here {")


def test_task_command_with_the_vlm(vlm_server, mug_scene, tmp_path, capsys):
    scene_dir, _ = mug_scene
    vlm_server.answer(json.dumps({"object": "mug", "parts": ["handle"], "mode": "single", "reason": "coffee"}))
    out = tmp_path / "task.json"
    args = ["task", "Coffee, please", "--scene", str(scene_dir), "--reasoner", "vlm", "--out", str(out)]
    args += ["--vlm-base-url", vlm_server.url, "--vlm-model", "test-model", "--vlm-api-key", "k"]
    assert cli.main(args) == 0
    task = load_task(out)
    assert (task.object, task.parts, task.mode) == ("mug", ["handle"], "single")
    assert task.resolve(task.part_masks[0]) == (scene_dir / "part_mask.png").resolve()
    body = vlm_server.requests[0]["body"]
    url = body["messages"][1]["content"][1]["image_url"]["url"]  # the scene's rgb.png went along
    assert base64.b64decode(url.split(",", 1)[1]) == (scene_dir / "rgb.png").read_bytes()
    assert body["response_format"]["json_schema"]["schema"]["properties"]["object"]["enum"] == ["mug"]

    vlm_server.script.append((401, api_error("bad key"), 0))
    capsys.readouterr()
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "authentication failed (401: bad key)" in err
