#!/usr/bin/env bash
# Reproduces the committed default model (models/default.grcv, models/default_int8.grcv). Without a Cornell
# folder: the synthetic base (synthetic scenes, training stages 1-3, int8 calibration, the held-out evaluation).
# With one: every fine-tuning experiment on real frames pcd0150-0189 that docs/training.md records (stages 4-16),
# ending with the bundled pair (stage 14 = cornell_default.grcv, and its int8). docs/training.md says what each
# stage cost on the 2-vCPU build machine. Needs the training build:
#   GRCONV_INSTALL_TRAINING=1 scripts/setup.sh && cmake --preset training && cmake --build build/training
# The Cornell grasping dataset is not redistributed here: download it yourself. CORNELL_DIR is any folder that
# holds pcd0150-pcd0189 (r.png, d.tiff, cpos.txt), flat or in sub-folders; the validation frames pcd0190-0199 are
# read from CORNELL_VAL (default ../shared/data/cornell/yoon-dongmin_Cornell-Dataset).
# Usage: scripts/train_default_model.sh [WORK_DIR [CORNELL_DIR]]   (default out/default-model)
set -euo pipefail
cornell_src=""
if [[ $# -ge 2 ]]; then
  [[ -d "$2" ]] || { echo "usage: $0 [WORK_DIR [CORNELL_DIR]] (CORNELL_DIR: a folder with Cornell pcd0150-pcd0189)" >&2; exit 2; }
  cornell_src=$(cd "$2" && pwd)
fi
cd "$(dirname "$0")/.."
work=${1:-out/default-model}
grconv=${GRCONV_TRAIN_BIN:-build/training/firmware-host/grconv}
[[ -x "$grconv" ]] || { echo "train_default_model: $grconv missing (build the training preset first)" >&2; exit 1; }
mkdir -p "$work"
work=$(cd "$work" && pwd)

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
val=${CORNELL_VAL:-../shared/data/cornell/yoon-dongmin_Cornell-Dataset}
if [[ -d "$val" ]]; then
  for m in default default_int8; do
    for d in parity corrected; do
      "$grconv" eval --model "$work/$m.grcv" --dataset cornell --root "$val" --decode $d --json "$work/$m.cornell.$d.json"
    done
  done
fi
[[ -n "$cornell_src" ]] || exit 0

# Fine-tuning on real frames (docs/training.md, Fine-tuning on real frames): pcd0150-0189 only. pcd0190-0199 validate and select
# the epoch; pcd0100-0149 are never read by this script.
[[ -f "$val/pcd0199cpos.txt" ]] || { echo "train_default_model: validation frames pcd0190-0199 missing in $val (set CORNELL_VAL)" >&2; exit 1; }
real="$work/cornell-train"
mkdir -p "$real"
for i in $(seq 150 189); do
  for suffix in r.png d.tiff cpos.txt; do
    f=$(find "$cornell_src" -name "pcd0${i}${suffix}" -print -quit)
    [[ -n "$f" ]] || { echo "train_default_model: pcd0${i}${suffix} not found under $cornell_src" >&2; exit 1; }
    ln -sfn "$f" "$real/pcd0${i}${suffix}"
  done
done
# The synthetic share of the mixed stage: seed 1 scenes 0-159 (a subset of the training scenes).
[[ -f "$work/synth160/pcd0159cpos.txt" ]] || "$grconv" synth --seed 1 --count 160 --out "$work/synth160"
# Layouts that `grconv train --dataset cornell` reads (a folder and its direct sub-folders): the 40 real frames five
# times (an epoch of 25 batches instead of 5), and the same plus the 160 synthetic scenes (45 batches).
mkdir -p "$work/mix"
for k in 0 1 2 3 4; do
  mkdir -p "$work/real-x5/c$k"
  for f in "$real"/*; do ln -sfn "$f" "$work/real-x5/c$k/"; done
  ln -sfn "$work/real-x5/c$k" "$work/mix/c$k"
done
ln -sfn "$work/synth160" "$work/mix/synth"

real_common=(--dataset cornell --val-root "$val" --val-limit 10 --channels 16 --input rgbd --input-size 224
             --width-norm 150 --zoom-min 0.5 --batch-size 8 --lr 1e-3 --dropout 0.1 --threads 1
             --init "$work/default.grcv")
# Stage 4: the real frames alone (pcd0165 is skipped: a NaN corner). Best epoch 2 of 2.
"$grconv" train "${real_common[@]}" --root "$work/real-x5" --seed 11 --epochs 2 \
  --checkpoints "$work/stage4" --out "$work/real_only.grcv"
# Stage 5: real and synthetic mixed. Best epoch 3 of 3.
"$grconv" train "${real_common[@]}" --root "$work/mix" --seed 12 --epochs 3 \
  --checkpoints "$work/stage5" --out "$work/mixed.grcv"
# Stage 6: the mix again, from stage 4's epoch 2. The recorded run stopped on its time limit after
# 27 of epoch 3's 45 batches; every epoch's order is seeded, so resuming with a 27-batch cap draws those batches.
"$grconv" train "${real_common[@]/$work\/default.grcv/$work/stage4/epoch_02.grcv}" --root "$work/mix" --seed 13 \
  --epochs 2 --checkpoints "$work/stage6" --out "$work/mixed_from_real.grcv"
"$grconv" train "${real_common[@]/$work\/default.grcv/$work/stage4/epoch_02.grcv}" --root "$work/mix" --seed 13 \
  --epochs 3 --steps-per-epoch 27 --resume --checkpoints "$work/stage6" --out "$work/mixed_from_real.grcv"

# int8 on 16 training frames, real and synthetic (pcd0165 left out: the calibration reader refuses its NaN corner).
mkdir -p "$work/calib/real" "$work/calib/synth"
for f in "$real"/*; do [[ $(basename "$f") == pcd0165* ]] || ln -sfn "$f" "$work/calib/real/"; done
for f in "$work"/synth160/pcd00[0-3]?{r.png,d.tiff,cpos.txt}; do ln -sfn "$f" "$work/calib/synth/"; done
for m in real_only mixed mixed_from_real; do
  "$grconv" quantize --model "$work/$m.grcv" --calib "$work/calib" --max-frames 16 --out "$work/${m}_int8.grcv"
  for q in $m ${m}_int8; do
    for d in parity corrected; do
      "$grconv" eval --model "$work/$q.grcv" --dataset cornell --root "$val" --decode $d --json "$work/$q.cornell.$d.json"
      "$grconv" eval --model "$work/$q.grcv" --dataset cornell --root "$work/test" --decode $d --json "$work/$q.test.$d.json"
    done
  done
done

# Stages 7-8 (docs/training.md, Runs, 2026-12-21): from stage 4's epoch 2, the mixes at lr 1e-4 with 40-batch
# epochs; mix10 = the real frames ten times + the 160 synthetic scenes (71 % real samples). Neither kept the real
# frames' gain, so neither is the bundled model.
mkdir -p "$work/mix10"
for k in 0 1 2 3 4 5 6 7 8 9; do
  mkdir -p "$work/real-x10/c$k"
  for f in "$real"/*; do ln -sfn "$f" "$work/real-x10/c$k/"; done
  ln -sfn "$work/real-x10/c$k" "$work/mix10/c$k"
done
ln -sfn "$work/synth160" "$work/mix10/synth"
slow=("${real_common[@]/$work\/default.grcv/$work/stage4/epoch_02.grcv}")
slow=("${slow[@]/1e-3/1e-4}")
"$grconv" train "${slow[@]}" --root "$work/mix10" --seed 21 --epochs 5 --steps-per-epoch 40 \
  --checkpoints "$work/stage7" --out "$work/mix10_slow.grcv"
"$grconv" train "${slow[@]}" --root "$work/mix" --seed 22 --epochs 5 --steps-per-epoch 40 \
  --checkpoints "$work/stage8" --out "$work/mix_slow.grcv"
# Stage 9: 89 % real samples — the real frames ten times and synthetic scenes 0-39; stopped after 2 epochs.
mkdir -p "$work/synth40" "$work/mix-real89"
for f in "$work"/synth160/pcd00[0-3]?{r.png,d.tiff,cpos.txt}; do ln -sfn "$f" "$work/synth40/"; done
for k in 0 1 2 3 4 5 6 7 8 9; do ln -sfn "$work/real-x10/c$k" "$work/mix-real89/c$k"; done
ln -sfn "$work/synth40" "$work/mix-real89/synth"
"$grconv" train "${slow[@]}" --root "$work/mix-real89" --seed 23 --epochs 2 --steps-per-epoch 40 \
  --checkpoints "$work/stage9" --out "$work/mix_real89.grcv"

# Stages 10-16 (docs/training.md, Runs, 2026-12-22): scenes from Cornell's own set-up (`grconv synth --setup cornell`:
# its oblique Kinect, range depth, board and backdrop, measured from the tiffs), so that the real frames are not
# the only examples of that camera. Training: seed 21 (480 scenes); held-out test: seed 23 (200).
[[ -f "$work/csynth/pcd0479cpos.txt" ]] || "$grconv" synth --setup cornell --seed 21 --count 480 --out "$work/csynth"
[[ -f "$work/ctest/pcd0199cpos.txt" ]] || "$grconv" synth --setup cornell --seed 23 --count 200 --out "$work/ctest"
# Layouts: mixc = real x5 + Cornell-set-up scenes + the 160 default-camera scenes (23 % real samples); csonly =
# no real frame at all; mixr10 = real x10 instead (37 % real).
mkdir -p "$work/mixc" "$work/csonly" "$work/mixr10"
for k in 0 1 2 3 4; do ln -sfn "$work/real-x5/c$k" "$work/mixc/c$k"; done
for k in 0 1 2 3 4 5 6 7 8 9; do ln -sfn "$work/real-x10/c$k" "$work/mixr10/c$k"; done
for layout in mixc csonly mixr10; do
  ln -sfn "$work/csynth" "$work/$layout/csynth"
  ln -sfn "$work/synth160" "$work/$layout/synth"
done
cornell_common=(--dataset cornell --val-root "$val" --val-limit 10 --channels 16 --input rgbd --input-size 224
                --width-norm 150 --zoom-min 0.5 --batch-size 8 --dropout 0.1 --threads 1 --steps-per-epoch 60)
# Stage 10: from the synthetic base, constant lr 1e-3, 8 epochs of 60 batches. Stage 11: the same without real frames.
"$grconv" train "${cornell_common[@]}" --init "$work/default.grcv" --lr 1e-3 --root "$work/mixc" --seed 21 \
  --epochs 8 --checkpoints "$work/stage10" --out "$work/cornell_mix.grcv"
"$grconv" train "${cornell_common[@]}" --init "$work/default.grcv" --lr 1e-3 --root "$work/csonly" --seed 22 \
  --epochs 8 --checkpoints "$work/stage11" --out "$work/cornell_synthetic_only.grcv"
# Stages 12-13: from stage 10's epoch 7, a cosine schedule 5e-4 -> 1e-5 over 8 epochs on mixc and mixr10.
for stage in 12 13; do
  layout=$([[ $stage == 12 ]] && echo mixc || echo mixr10)
  "$grconv" train "${cornell_common[@]}" --init "$work/stage10/epoch_07.grcv" --lr 5e-4 --lr-schedule cosine \
    --lr-min 1e-5 --root "$work/$layout" --seed $((19 + stage)) --epochs 8 --checkpoints "$work/stage$stage" \
    --out "$work/${layout}_cosine.grcv"
done
# Stage 14 (the bundled default): from stage 13's epoch 6 on mixr20 (real x20, 55 % real samples), cosine
# 3e-4 -> 1e-5 over 6 epochs; its output is the best validation epoch (2). Stage 15: from stage 13's epoch 5
# on mixr10, cosine 2e-4 -> 1e-6.
mkdir -p "$work/mixr20"
for k in $(seq 0 19); do
  mkdir -p "$work/real-x20/c$k"
  for f in "$real"/*; do ln -sfn "$f" "$work/real-x20/c$k/"; done
  ln -sfn "$work/real-x20/c$k" "$work/mixr20/c$k"
done
ln -sfn "$work/csynth" "$work/mixr20/csynth"
ln -sfn "$work/synth160" "$work/mixr20/synth"
"$grconv" train "${cornell_common[@]}" --init "$work/stage13/epoch_06.grcv" --lr 3e-4 --lr-schedule cosine \
  --lr-min 1e-5 --root "$work/mixr20" --seed 41 --epochs 6 --checkpoints "$work/stage14" \
  --out "$work/cornell_default.grcv"
"$grconv" train "${cornell_common[@]}" --init "$work/stage13/epoch_05.grcv" --lr 2e-4 --lr-schedule cosine \
  --lr-min 1e-6 --root "$work/mixr10" --seed 42 --epochs 6 --checkpoints "$work/stage15" \
  --out "$work/mixr10_slow_cosine.grcv"
# Stage 16: from stage 14's output at a lower rate, cosine 1e-4 -> 1e-6; it did not improve on it.
"$grconv" train "${cornell_common[@]}" --init "$work/cornell_default.grcv" --lr 1e-4 --lr-schedule cosine \
  --lr-min 1e-6 --root "$work/mixr20" --seed 51 --epochs 6 --checkpoints "$work/stage16" \
  --out "$work/mixr20_slow_cosine.grcv"

# The bundled pair: stage 14's model and its int8 on the real + synthetic calibration folder.
"$grconv" quantize --model "$work/cornell_default.grcv" --calib "$work/calib" --max-frames 16 \
  --out "$work/cornell_default_int8.grcv"
for m in cornell_default cornell_default_int8; do
  for d in parity corrected; do
    "$grconv" eval --model "$work/$m.grcv" --dataset cornell --root "$val" --decode $d --json "$work/$m.cornell.$d.json"
  done
  "$grconv" eval --model "$work/$m.grcv" --dataset cornell --root "$work/test" --json "$work/$m.test.json"
  "$grconv" eval --model "$work/$m.grcv" --dataset cornell --root "$work/ctest" --json "$work/$m.ctest.json"
done
echo "train_default_model: $work/cornell_default.grcv and $work/cornell_default_int8.grcv are models/default.grcv and models/default_int8.grcv"
