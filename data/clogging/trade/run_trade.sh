#!/bin/sh
# The clogging trade study (issue 21.5): <s> at D/d 3 and 3.5 (monodisperse) against a
# softened Young's modulus at the same dt / t_R (0.196: dt = 3 us x sqrt(1e9 / E)), and
# against Box2D. Resumable: finished runs are reused. The runs go to out/clog_trade/.
#   HOPPER=path/to/hopper JOBS=2 data/clogging/trade/run_trade.sh
set -e
cd "$(dirname "$0")/../../.."
H=${HOPPER:-build/hopper}
J=${JOBS:-2}
O=${O:-out/clog_trade}
$H clog-tradeoff data/clogging/scene.toml --ratios 3 3.5 --youngs 1e9 3e8 1e8 3e7 --box2d \
    --avalanches 100 --cap-s 150 --jobs $J --quiet --out $O
