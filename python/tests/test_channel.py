"""The --watch channel with both sides running as separate processes: this
Python process feeds tasks, the C++ binary serves them."""
import subprocess
from dataclasses import replace

import pytest

from unidiffgrasp import channel
from unidiffgrasp.messages import MessageError, load_task

from test_binary_handoff import grasp_exe


def test_python_feeds_the_binary_through_the_channel(mug_scene, tmp_path):
    scene_dir, _ = mug_scene
    task = load_task(scene_dir / "task.json")
    chan = tmp_path / "channel"
    chan.mkdir()
    server = subprocess.Popen([str(grasp_exe()), "--watch", str(chan), "--watch-idle", "60", "--quiet"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ids = []
        for k in range(2):
            t = replace(task, id=f"mug-{k}")
            channel.submit(chan, t)
            ids.append(t.id)
        broken = replace(task, id="broken", scene=str(tmp_path / "missing.ply"))
        channel.submit(chan, broken)
        for task_id in ids:
            res = channel.wait_for_result(chan, task_id, timeout_s=60)
            assert res["type"] == "unidiffgrasp.result" and res["id"] == task_id
            assert res["status"] in ("ok", "no_grasp") and res["candidates"]["samples"] > 0
            assert res["candidates"]["part_points"] > 0
        with pytest.raises(MessageError, match="missing.ply"):
            channel.wait_for_result(chan, "broken", timeout_s=60)
        channel.stop(chan)
        assert server.wait(timeout=30) == 0
    finally:
        if server.poll() is None:
            server.kill()
    assert (chan / "results" / "mug-0.png").exists()
    assert not list((chan / "tasks").glob("*.json"))  # all moved to tasks/done
