#!/bin/sh
# The cost of a DEM clogging point at D/d = 4 with 200 avalanches on 2 cores (issue 21
# target: under 10 minutes), at the softened setting the trade study supports (E 3e7 Pa,
# dt at the scene's fraction of its stability limit): two independent piles (seeds 1 and 2),
# 100 avalanches each, one process per core. Prints the wall time of the pair.
#   HOPPER=path/to/hopper data/clogging/trade/run_cost.sh
set -e
cd "$(dirname "$0")/../../.."
H=${HOPPER:-build/hopper}
O=${O:-out/clog_cost}
S="data/clogging/scene.toml --engines dem --mixtures 0 --ratios 4 --avalanches 100 --cap-s 600 --jobs 1 --quiet
   --set material.youngs_modulus_pa=3e7 --set material.wall_youngs_modulus_pa=3e7 --set time.dt_s=1.28497e-05"
t0=$(date +%s)
$H clog-study $S --seed 1 --out $O/seed1 >$O.seed1.log 2>&1 &
p=$!
$H clog-study $S --seed 2 --out $O/seed2 >$O.seed2.log 2>&1
wait $p
echo "wall seconds for 2 x 100 avalanches on 2 processes: $(( $(date +%s) - t0 ))"
tail -n 6 $O.seed1.log $O.seed2.log
