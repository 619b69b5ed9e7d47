#!/usr/bin/env bash
# train_eval.sh POMONA SCENARIO DIR: a tiny dataset; `pomona train rpn` and `train grasp` for an
# epoch each (small nets), refusing to overwrite a checkpoint and resuming it; starting from
# trained weights (--init) and refusing an unusable file; `pomona eval` with
# the new weights writes metrics and example pictures for a3n, classical and oracle; `pomona run`
# takes them.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
size="--set cameras.base.width=160 --set cameras.base.height=120 --set cameras.wrist.width=160 --set cameras.wrist.height=120"
"$pomona" dataset "$scenario" --frames 6 --out "$dir/ds" $size > /dev/null
tiny="--width 0.35 --input-size 64 --neck-channels 16 --prototypes 8 --batch 2"
"$pomona" train rpn --data "$dir/ds" --out "$dir/m/rpn.pt" --epochs 1 $tiny 2> "$dir/train.txt"
for f in rpn.pt rpn.losses.csv rpn.ckpt/state.json; do
  [ -s "$dir/m/$f" ] || { echo "missing: m/$f"; exit 1; }
done
# The checkpoint is the two files state.json names, and no other.
for key in model optim; do
  f=$(sed -n "s/.*\"$key\":\"\([^\"]*\)\".*/\1/p" "$dir/m/rpn.ckpt/state.json")
  [ -s "$dir/m/rpn.ckpt/$f" ] || { echo "state.json names a missing $key file '$f'"; exit 1; }
done
[ "$(ls "$dir/m/rpn.ckpt" | grep -c -E '^(model|optim)')" -eq 2 ] || { echo "old checkpoint files left"; ls "$dir/m/rpn.ckpt"; exit 1; }
set +e
"$pomona" train rpn --data "$dir/ds" --out "$dir/m/rpn.pt" --epochs 2 $tiny 2> "$dir/err.txt"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "expected exit 2 for an existing checkpoint, got $rc"; exit 1; }
grep -q "pass --resume" "$dir/err.txt"
"$pomona" train rpn --data "$dir/ds" --out "$dir/m/rpn.pt" --epochs 2 --resume 2> /dev/null | grep -q "done"
[ "$(grep -c ',train,' "$dir/m/rpn.losses.csv")" -eq 2 ] || { echo "expected 2 train rows"; exit 1; }
# --init: the architecture and weights come from the file (no tiny flags given), a cosine schedule
"$pomona" train rpn --data "$dir/ds" --init "$dir/m/rpn.pt" --out "$dir/m/rpn2.pt" --epochs 1 --batch 2 \
  --lr-schedule cosine 2> "$dir/train2.txt" | grep -q "starting from the weights in $dir/m/rpn.pt"
grep -q '"width":0.35' "$dir/m/rpn2.ckpt/config.json" || { echo "--init did not take the file's architecture"; exit 1; }
set +e
"$pomona" train rpn --data "$dir/ds" --init "$dir/ds/annotations.json" --out "$dir/m/bad.pt" 2> "$dir/err.txt"
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q -- "--init: .*annotations.json" "$dir/err.txt" || { echo "bad --init: rc $rc"; cat "$dir/err.txt"; exit 1; }
[ ! -e "$dir/m/bad.ckpt" ] || { echo "a bad --init left a checkpoint folder"; exit 1; }
"$pomona" train grasp --data "$dir/ds" --out "$dir/m/grasp.pt" --epochs 1 --points 32 --batch 8 2> /dev/null \
  | grep -q "training fruit"
"$pomona" eval --data "$dir/ds" --rpn "$dir/m/rpn.pt" --grasp "$dir/m/grasp.pt" --out "$dir/eval" \
  --max-fruit 40 --robustness-fruit 10 2> /dev/null > /dev/null
for key in '"a3n"' '"classical"' '"oracle"' '"rmse_centre_cm_at_0.4m"' '"outliers_40"' '"robustness_at_0.4m"' '"rpn_ms_per_frame"'; do
  grep -q "$key" "$dir/eval/metrics.json" || { echo "metrics.json lacks $key"; exit 1; }
done
grep -q "| oracle | 1.000 |" "$dir/eval/metrics.md" || { echo "oracle F1 is not 1"; cat "$dir/eval/metrics.md"; exit 1; }
for m in a3n classical oracle; do
  [ -s "$dir/eval/examples_$m.png" ] || { echo "no examples_$m.png"; exit 1; }
done
echo "train and eval ok"
