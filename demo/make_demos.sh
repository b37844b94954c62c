#!/usr/bin/env bash
# Regenerates the committed demo scenes demo/mug and demo/pot (about 4 s).
#   python3 -m venv .venv && .venv/bin/pip install -e 'python[dev]'   # once
#   bash demo/make_demos.sh
# Same seed, same scene: rerunning gives byte-identical files. The scene is
# written as depth.png (16-bit, 0.1 mm per count) so that the folders stay
# small enough to commit (about 2.5 MB each, against 15 MB with scene.ply).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
ug="${UNIDIFFGRASP:-$root/.venv/bin/unidiffgrasp}"
[ -x "$ug" ] || ug="$(command -v unidiffgrasp)"
# mug in clutter, its handle side-on to the camera (single-arm: the handle)
rm -rf "$root/demo/mug" && "$ug" scene --category mug --seed 7 --distractors 2 --depth-png --out "$root/demo/mug"
# pot with its two handles to the robot's left and right (dual-arm)
rm -rf "$root/demo/pot" && "$ug" scene --category pot --seed 35 --distractors 2 --depth-png --out "$root/demo/pot"
