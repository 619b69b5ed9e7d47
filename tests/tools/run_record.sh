#!/usr/bin/env bash
# run_record.sh POMONA SCENARIO DIR: `pomona run --record` writes per episode the video, the
# base view of the scan and of the rescan, the overview and wrist stills of every pick, and the
# final map; each file non-empty, the PNGs and the video (H.264 MP4) in their formats.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
"$pomona" run "$scenario" --record "$dir/rec" --out "$dir/out" >/dev/null 2>&1
attempts=$(grep -o '"attempt":' "$dir/out/episodes.jsonl" | wc -l)
picks=$(ls "$dir/rec" | grep -c '^episode_0_pick_.*_overview\.png$' || true)
# Every attempt that planned a motion has an overview still; lost targets (no motion) do not.
if [ "$picks" -lt 1 ] || [ "$picks" -gt "$attempts" ]; then
  echo "$picks pick overviews for $attempts attempts"; exit 1
fi
for f in episode_0.mp4 episode_0_base_view.png episode_0_base_view_2.png episode_0_map.bt \
         episode_0_pick_01_overview.png episode_0_pick_01_wrist.png; do
  [ -s "$dir/rec/$f" ] || { echo "missing or empty: $f"; exit 1; }
done
for f in "$dir"/rec/*.png; do
  [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || { echo "not a PNG: $f"; exit 1; }
done
head -c 12 "$dir/rec/episode_0.mp4" | grep -q ftyp || { echo "episode_0.mp4 is not an MP4"; exit 1; }
# H.264 (what browsers play): an avc1 sample entry and its avcC configuration in the header.
grep -qa avcC "$dir/rec/episode_0.mp4" || { echo "episode_0.mp4 is not H.264 (no avcC box)"; exit 1; }
echo "pomona run --record wrote $(ls "$dir/rec" | wc -l) files"
