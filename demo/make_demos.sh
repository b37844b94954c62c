#!/usr/bin/env bash
# Regenerates the committed demo scenes demo/mug and demo/pot (about 4 s).
#   python3 -m venv .venv && .venv/bin/pip install -e 'python[dev]'   # once
#   bash demo/make_demos.sh
# Same seed, same scene: rerunning gives byte-identical files.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
ug="${UNIDIFFGRASP:-$root/.venv/bin/unidiffgrasp}"
[ -x "$ug" ] || ug="$(command -v unidiffgrasp)"
# mug in clutter, its handle side-on to the camera (single-arm: the handle)
rm -rf "$root/demo/mug" && "$ug" scene --category mug --seed 7 --distractors 2 --out "$root/demo/mug"
# pot with its two handles to the robot's left and right (dual-arm)
rm -rf "$root/demo/pot" && "$ug" scene --category pot --seed 35 --distractors 2 --out "$root/demo/pot"
