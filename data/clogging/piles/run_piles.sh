#!/bin/sh
# Issue 20: does one pile's error of <s> (the standard error over its avalanches) carry the
# pile-to-pile scatter? Box2D (the cheap engine), monodisperse, D/d 3, the study's scene and
# protocol, 4 more independent piles (seeds 2-5; seed 1 is the study's own, box2d_xb0_long, 150
# avalanches) of 100 avalanches each, two at a time; then
# summarize.py tests the piles' <s> against their own errors (chi^2) and writes piles.md.
# Resumable (clog-study reuses finished runs).
#   HOPPER=path/to/hopper data/clogging/piles/run_piles.sh
set -e
cd "$(dirname "$0")/../../.."
H=${HOPPER:-build/hopper}
O=${O:-out/clog_piles}
S="data/clogging/scene.toml --engines box2d --mixtures 0 --ratios 3 --avalanches 100 --cap-s 600 --jobs 1 --quiet"
mkdir -p "$O"
for pair in "2 3" "4 5"; do
  set -- $pair
  $H clog-study $S --seed $1 --out $O/seed$1 >$O/seed$1.log 2>&1 & p=$!
  $H clog-study $S --seed $2 --out $O/seed$2 >$O/seed$2.log 2>&1
  wait $p
done
for s in 2 3 4 5; do
  mkdir -p data/clogging/piles/seed$s && cp $O/seed$s/clogging_study.json data/clogging/piles/seed$s/
done
/usr/bin/python3 data/clogging/piles/summarize.py data/clogging/piles >data/clogging/piles/piles.md
cat data/clogging/piles/piles.md
