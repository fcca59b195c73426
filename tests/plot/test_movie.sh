#!/usr/bin/env bash
# `hopper movie` as a user meets it: a tiny DEM and Box2D run with a dense-snapshot
# window, movies of one and two panels (frame counts, pixel sizes, arches drawn), and the
# exit code 2 of every bad input with nothing written.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
py=/usr/bin/python3
if ! $py -c "import matplotlib, numpy, PIL" 2>/dev/null; then
  echo "SKIP: $py lacks matplotlib/numpy/PIL (bash scripts/setup.sh)"
  exit 0
fi
EXPECT_REGEX=1
source tests/harness.sh
# GIF frames and size: "N W H"
gif_info() { $py -c "from PIL import Image; im = Image.open('$1'); print(im.n_frames, *im.size)"; }

# 150 grains in a 60 mm hopper; ordinary snapshots every 0.02 s, every 0.01 s in the
# window [0.04, 0.08) s after the outlet opens: 0 .02 .04 .05 .06 .07 .08 .10 .12.
tiny=(--set fill.grain_count=150 --set hopper.height_mm=60 --set fill.fill_height_mm=40
      --set run.transient_s=0.02 --set run.duration_s=0.1 --set output.snapshot_interval_s=0.02
      --set output.dense_snapshot_from_s=0.04 --set output.dense_snapshot_to_s=0.08
      --set output.dense_snapshot_interval_s=0.01 --set output.vtp=false --quiet)
expect 0 "150 grains" -- "$hopper" run data/scenes/default.toml --out "$tmp/dem" "${tiny[@]}"
expect 0 "150 grains" -- "$hopper" run data/scenes/default.toml --out "$tmp/b2" --engine box2d "${tiny[@]}"
times=$($py -c "
import sys; sys.path.insert(0, 'scripts')
from hopperplot import readers
r = readers.read_run('$tmp/dem')
print(' '.join(f'{t - r.open_time_s:.3f}' for t in r.snapshot_times_s))")
[ "$times" = "0.000 0.020 0.040 0.050 0.060 0.070 0.080 0.100 0.120" ] && ok ||
  bad "dense window: snapshot times since opening are '$times'"
expect 2 "dense_snapshot_to_s" -- "$hopper" check data/scenes/default.toml \
  --set output.dense_snapshot_from_s=0.5 --set output.dense_snapshot_to_s=0.2

# One panel, GIF: one frame per snapshot; the pixel size scales with --dpi.
expect 0 "9 frames" -- "$hopper" movie "$tmp/dem" --out "$tmp/one40.gif" --dpi 40 --fps 10
expect 0 "9 frames" -- "$hopper" movie "$tmp/dem" --out "$tmp/one80.gif" --dpi 80 --fps 10 --color speed
read -r n1 w1 h1 <<<"$(gif_info "$tmp/one40.gif")"
read -r n2 w2 h2 <<<"$(gif_info "$tmp/one80.gif")"
[ "$n1" = 9 ] && [ "$n2" = 9 ] && ok || bad "GIF frame counts $n1, $n2 (wanted 9)"
[ $((h1 % 2)) = 0 ] && [ $((w1 % 2)) = 0 ] && [ $((h2 - 2 * h1)) -le 2 ] && [ $((2 * h1 - h2)) -le 2 ] && ok ||
  bad "GIF sizes ${w1}x$h1 at dpi 40, ${w2}x$h2 at dpi 80 (wanted even, doubling)"
ls -a "$tmp" | grep -q '\.tmp' && bad "a temporary movie file was left behind" || ok

# Two panels: frames at the common times, same height, wider than one panel.
expect 0 "9 frames" -- "$hopper" movie "$tmp/dem" "$tmp/b2" --out "$tmp/two.gif" --dpi 40 --color force
read -r n3 w3 h3 <<<"$(gif_info "$tmp/two.gif")"
[ "$n3" = 9 ] && [ "$h3" = "$h1" ] && [ "$w3" -gt "$((w1 + w1 / 3))" ] && ok ||
  bad "two-panel GIF ${n3} frames ${w3}x$h3 (one panel ${w1}x$h1)"
if command -v ffprobe >/dev/null && command -v ffmpeg >/dev/null; then
  expect 0 "9 frames" -- "$hopper" movie "$tmp/dem" "$tmp/b2" --out "$tmp/two.mp4" --dpi 40 --fps 30 --color force
  probe=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames,width,height,codec_name \
    -of csv=p=0 "$tmp/two.mp4")
  [ "$probe" = "h264,$w3,$h3,9" ] && ok || bad "ffprobe of two.mp4: '$probe' (wanted h264,$w3,$h3,9)"
else
  echo "note: no ffmpeg/ffprobe, MP4 not tested"
fi
# Without ffmpeg (not on PATH) an .mp4 request falls back to a GIF of that name.
expect 0 "ffmpeg not found" -- env PATH=/nonexistent PYTHONPATH=scripts $py -m hopperplot.movie "$tmp/dem" \
  --out "$tmp/noff.mp4" --dpi 40
[ -s "$tmp/noff.gif" ] && [ ! -e "$tmp/noff.mp4" ] && [ "$(gif_info "$tmp/noff.gif")" = "9 $w1 $h1" ] && ok ||
  bad "no GIF fallback without ffmpeg"

# A window of frames, and a still.
expect 0 "5 frames" -- "$hopper" movie "$tmp/dem" --out "$tmp/win.gif" --dpi 40 --from 0.04 --to 0.08
expect 0 "1 frame," -- "$hopper" movie "$tmp/dem" "$tmp/b2" --out "$tmp/still.png" --dpi 40 --color force --from 0.05
[ "$($py -c "from PIL import Image; print(*Image.open('$tmp/still.png').size)")" = "$w3 $h3" ] && ok ||
  bad "still.png is not the size of the two-panel movie"

# Clogging arches (hand-made results.json): outlined in red from t_s on, not before.
cp -r "$tmp/dem" "$tmp/arch"
$py - "$tmp/arch" <<'EOF'
import json, sys
sys.path.insert(0, "scripts")
from hopperplot import readers
r = readers.read_run(sys.argv[1])
s = readers.read_snapshot(r.snapshot_files[5])
near = [int(i) for i, x, y in zip(s.id, s.x_m, s.y_m) if abs(y - r.hopper.baffle_height_m) < 0.004][:8]
j = r.results
j["clogging"] = {"arches": [{"t_s": float(r.snapshot_times_s[5]), "grain_ids": near}]}
(r.path / "results.json").write_text(json.dumps(j))
EOF
expect 0 "9 frames" -- "$hopper" movie "$tmp/arch" --out "$tmp/arch.gif" --dpi 60
red=$($py -c "
from PIL import Image
import numpy as np
im = Image.open('$tmp/arch.gif')
def red(k):
    im.seek(k); a = np.asarray(im.convert('RGB')).astype(int)
    return int(((abs(a[..., 0] - 214) < 30) & (a[..., 1] < 80) & (a[..., 2] < 80)).sum())
print(red(4), red(5), red(8))")
read -r r4 r5 r8 <<<"$red"
[ "$r5" -gt $((r4 + 20)) ] && [ "$r8" -gt $((r4 + 20)) ] && ok || bad "arch pixels before/at/after: $red"

# Bad input: exit 2, one line naming what is wrong, nothing written.
mkdir -p "$tmp/err" "$tmp/nosnap/snapshots" "$tmp/notres" "$tmp/shifted"
cp "$tmp/dem/results.json" "$tmp/nosnap/"
echo '{"schema": "something-else"}' > "$tmp/notres/results.json"
cp -r "$tmp/b2/." "$tmp/shifted/"
for f in "$tmp/shifted/snapshots/"*.csv; do  # 1 s later: no common times within half a sample
  $py -c "
import re, sys; p = sys.argv[1]; s = open(p).read()
open(p, 'w').write(re.sub(r't_s = ([0-9.e+-]+)', lambda m: f't_s = {float(m.group(1)) + 1.0:.9g}', s, count=1))" "$f"
done
o="$tmp/err/m.gif"
expect 2 "has no snapshots" -- "$hopper" movie "$tmp/nosnap" --out "$o"
expect 2 "no snapshots at common times" -- "$hopper" movie "$tmp/dem" "$tmp/shifted" --out "$o"
expect 2 "results.json: missing" -- "$hopper" movie "$tmp/err" --out "$o"
expect 2 "not a hopper-results file" -- "$hopper" movie "$tmp/notres" --out "$o"
expect 2 "no such run directory" -- "$hopper" movie "$tmp/nowhere" --out "$o"
expect 2 "--color: 'rainbow' is not one of" -- "$hopper" movie "$tmp/dem" --out "$o" --color rainbow
expect 2 "--fps: 0 is outside \[1, 120\]" -- "$hopper" movie "$tmp/dem" --out "$o" --fps 0
expect 2 "--fps: 121 is outside" -- "$hopper" movie "$tmp/dem" --out "$o" --fps 121
expect 2 "does not exist" -- "$hopper" movie "$tmp/dem" --out "$tmp/no/such/dir/m.gif"
expect 2 "no snapshot of .* in that window" -- "$hopper" movie "$tmp/dem" --out "$o" --from 5
expect 2 "must end in .mp4 or .gif" -- "$hopper" movie "$tmp/dem" --out "$tmp/err/m.avi"
expect 2 "run .bash scripts/setup.sh" -- env PYTHONPATH=scripts $py -S -m hopperplot.movie "$tmp/dem"  # no matplotlib
[ -z "$(ls -A "$tmp/err")" ] && ok || bad "a refused movie wrote: $(ls -A "$tmp/err")"
finish
