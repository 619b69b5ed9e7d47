#!/usr/bin/env bash
# train_eval.sh POMONA SCENARIO DIR: a tiny dataset; `pomona train rpn` and `train grasp` for an
# epoch each (small nets), refusing to overwrite a checkpoint and resuming it; `pomona eval` with
# the new weights writes metrics for a3n, classical and oracle; `pomona run` takes them.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
size="--set cameras.base.width=160 --set cameras.base.height=120 --set cameras.wrist.width=160 --set cameras.wrist.height=120"
"$pomona" dataset "$scenario" --frames 6 --out "$dir/ds" $size > /dev/null
tiny="--width 0.35 --input-size 64 --neck-channels 16 --prototypes 8 --batch 2"
"$pomona" train rpn --data "$dir/ds" --out "$dir/m/rpn.pt" --epochs 1 $tiny 2> "$dir/train.txt"
for f in rpn.pt rpn.losses.csv rpn.ckpt/state.json rpn.ckpt/optim.pt; do
  [ -s "$dir/m/$f" ] || { echo "missing: m/$f"; exit 1; }
done
set +e
"$pomona" train rpn --data "$dir/ds" --out "$dir/m/rpn.pt" --epochs 2 $tiny 2> "$dir/err.txt"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "expected exit 2 for an existing checkpoint, got $rc"; exit 1; }
grep -q "pass --resume" "$dir/err.txt"
"$pomona" train rpn --data "$dir/ds" --out "$dir/m/rpn.pt" --epochs 2 --resume 2> /dev/null | grep -q "done"
[ "$(grep -c ',train,' "$dir/m/rpn.losses.csv")" -eq 2 ] || { echo "expected 2 train rows"; exit 1; }
"$pomona" train grasp --data "$dir/ds" --out "$dir/m/grasp.pt" --epochs 1 --points 32 --batch 8 2> /dev/null \
  | grep -q "training fruit"
"$pomona" eval --data "$dir/ds" --rpn "$dir/m/rpn.pt" --grasp "$dir/m/grasp.pt" --out "$dir/eval" \
  --max-fruit 40 --robustness-fruit 10 2> /dev/null > /dev/null
for key in '"a3n"' '"classical"' '"oracle"' '"rmse_centre_cm_at_0.4m"' '"outliers_40"' '"rpn_ms_per_frame"'; do
  grep -q "$key" "$dir/eval/metrics.json" || { echo "metrics.json lacks $key"; exit 1; }
done
grep -q "| oracle | 1.000 |" "$dir/eval/metrics.md" || { echo "oracle F1 is not 1"; cat "$dir/eval/metrics.md"; exit 1; }
echo "train and eval ok"
