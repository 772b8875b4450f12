#!/usr/bin/env bash
# Reproduces the committed default model (models/default.grcv, models/default_int8.grcv): synthetic scenes,
# three training stages, int8 calibration and the held-out evaluation. docs/training.md records what each stage
# cost on the 2-vCPU build machine (about 3 hours of one core in all). Needs the training build:
#   GRCONV_INSTALL_TRAINING=1 scripts/setup.sh && cmake --preset training && cmake --build build/training
# Usage: scripts/train_default_model.sh [WORK_DIR]   (default out/default-model)
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-out/default-model}
grconv=${GRCONV_TRAIN_BIN:-build/training/firmware-host/grconv}
[[ -x "$grconv" ]] || { echo "train_default_model: $grconv missing (build the training preset first)" >&2; exit 1; }
mkdir -p "$work"

# Scenes: every scene depends only on (seed, index), so these files are the ones the model was trained on.
# Training: seed 1, scenes 0-327 and 600-921 (650); validation: seed 2 (100); held-out test: seed 3 (200).
[[ -f "$work/train/pcd0921cpos.txt" ]] || {
  "$grconv" synth --seed 1 --count 328 --out "$work/train"
  "$grconv" synth --seed 1 --first 600 --count 322 --out "$work/train"
}
[[ -f "$work/val/pcd0099cpos.txt" ]] || "$grconv" synth --seed 2 --count 100 --out "$work/val"
[[ -f "$work/test/pcd0199cpos.txt" ]] || "$grconv" synth --seed 3 --count 200 --out "$work/test"

common=(--dataset synthetic --root "$work/train" --val-root "$work/val" --channels 16 --input rgbd
        --batch-size 8 --lr 1e-3 --dropout 0.1 --steps-per-epoch 100 --val-limit 50 --threads 1)

# Stage 1: 128² crops (3× cheaper per step), validated at 224². 7 epochs.
"$grconv" train "${common[@]}" --input-size 128 --val-input-size 224 --seed 1 --epochs 7 \
  --checkpoints "$work/stage1" --out "$work/stage1.grcv"
# Stage 2: 224² crops from stage 1's last epoch. 7 epochs.
"$grconv" train "${common[@]}" --input-size 224 --seed 2 --epochs 7 --init "$work/stage1/epoch_07.grcv" \
  --checkpoints "$work/stage2" --out "$work/stage2.grcv"
# Stage 3: the width target /150 (what the decoder's × 150 reads back) and zoom U(0.8, 1), from stage 2. 8 epochs;
# the output is the best validation epoch (8: 94 % of 50, validation loss 0.0355).
"$grconv" train "${common[@]}" --input-size 224 --seed 3 --epochs 8 --width-norm 150 \
  --zoom-min 0.8 --init "$work/stage2/epoch_07.grcv" --checkpoints "$work/stage3" --out "$work/default.grcv"

# int8: MSE calibration on 16 training scenes (never the test scenes).
"$grconv" quantize --model "$work/default.grcv" --calib "$work/train" --max-frames 16 --out "$work/default_int8.grcv"

# Held-out synthetic test set (seed 3) and the real Cornell samples when ../shared is present.
for m in default default_int8; do
  "$grconv" eval --model "$work/$m.grcv" --dataset cornell --root "$work/test" --json "$work/$m.test.json"
done
cornell=../shared/data/cornell/yoon-dongmin_Cornell-Dataset
if [[ -d "$cornell" ]]; then
  for m in default default_int8; do
    "$grconv" eval --model "$work/$m.grcv" --dataset cornell --root "$cornell" --json "$work/$m.cornell.json"
  done
fi
