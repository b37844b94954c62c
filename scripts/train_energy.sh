#!/usr/bin/env bash
# Reproduces the shipped grasp energy (models/energy/energy.bin) and its
# figures: the training data, training, export with the parity fixture, and
# the quality and speed evaluations on held-out objects. Data goes to
# ${DATA:-/tmp/unidiff_data} (outside git). Takes about 1 h 40 min on the
# 2-core development machine (data 15 min, training 73 min, evaluation 10 min).
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=${DATA:-/tmp/unidiff_data}
PY=.venv/bin/python
UG=.venv/bin/unidiffgrasp
[ -x build/unidiff_label ] || scripts/setup.sh

# Training objects: 200 with seed 0 and 478 with seed 1 (the shipped model's
# second set was stopped at 478 of 700 to start training), then 110 held-out
# objects with seed 7 (instances no training seed draws).
[ -f "$DATA/train0/summary.json" ] || $UG dataset --out "$DATA/train0" --objects 200 --seed 0
[ -f "$DATA/train1/summary.json" ] || $UG dataset --out "$DATA/train1" --objects 478 --seed 1
[ -f "$DATA/test/summary.json" ] || $UG dataset --out "$DATA/test" --objects 110 --seed 7

# 55 min capped (about 3,300 of the 6,000 planned steps on this machine), then
# 18 min more from there with the learning rate falling from 5e-4 to 0.
$UG train --data "$DATA/train0" "$DATA/train1" --out "$DATA/energy_main.pt" --steps 6000 --minutes 55
$UG train --data "$DATA/train0" "$DATA/train1" --init "$DATA/energy_main.pt" --lr 5e-4 --steps 1800 --minutes 18 \
  --out "$DATA/energy.pt"
$UG export --checkpoint "$DATA/energy.pt" --out models/energy/energy.bin --parity tests/data/energy_parity.json

$PY -m energy_export.evaluate --data "$DATA/test" --json "$DATA/quality.json"
$PY -m energy_export.bench
