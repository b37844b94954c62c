"""The file channel between the Python layer and ``unidiff_grasp --watch DIR``
(DESIGN.md, LCM-style file handoff): tasks go into ``DIR/tasks/<id>.json``
(written atomically), results come back as ``DIR/results/<id>.json``, a bad
task as ``DIR/results/<file>.error``; ``DIR/stop`` ends the server."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from .messages import MessageError, Task, read_json, save_task


def submit(channel: Path | str, task: Task) -> Path:
    """Put ``task`` in the channel, its paths made absolute (the file moves once served)."""
    tasks = Path(channel) / "tasks"
    tasks.mkdir(parents=True, exist_ok=True)
    absolute = replace(
        task,
        scene=str(task.resolve(task.scene)),
        object_mask=None if task.object_mask is None else str(task.resolve(task.object_mask)),
        part_masks=[str(task.resolve(p)) for p in task.part_masks],
    )
    path = tasks / f"{task.id}.json"
    save_task(absolute, path)
    return path


def wait_for_result(channel: Path | str, task_id: str, timeout_s: float = 60.0, poll_s: float = 0.05) -> dict[str, Any]:
    """The result of task ``task_id``; MessageError if the binary rejected it or none came in time."""
    results = Path(channel) / "results"
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        result = results / f"{task_id}.json"
        if result.exists():
            return read_json(result)
        error = results / f"{task_id}.error"
        if error.exists():
            raise MessageError(str(error), error.read_text().strip())
        time.sleep(poll_s)
    raise MessageError(str(results), f"no result for task '{task_id}' within {timeout_s:.0f} s")


def stop(channel: Path | str) -> None:
    """Ask the server to stop."""
    (Path(channel) / "stop").touch()
