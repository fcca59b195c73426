#!/usr/bin/env bash
# Regression goldens (issue 10): every case of data/golden/cases.tsv is rerun and compared
# with its golden results through `hopper compare`. The same build (compiler, target,
# flags: the results' "build") must reproduce every number and every sample bit for bit
# (data/tolerances/identical.toml); another build is held to the case's own tolerances.toml
# (data/tolerances/regression.toml for a case without one), which a plain rerun must pass.
# Then the check that cannot pass by accident: the same cases with a force term perturbed
# by 1 % must fail under identical.toml; under the golden's own set they are judged (never
# NOTHING JUDGED), fail where the set can see 1 % (two grains) and move smoothly where it
# judges a chaotic discharge statistically (dem_short's flow rate within its errors).
#   HOPPER_REGEN_GOLDEN=1 bash tests/golden/test_golden.sh build/hopper   # rewrite the goldens
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
source tests/harness.sh
py=/usr/bin/python3
build_of() { $py -c "import json,sys; print(json.load(open(sys.argv[1])).get('build', ''))" "$1/results.json"; }

declare -A args
while IFS=$'\t' read -r name a; do
  [ -z "$name" ] || [ "${name:0:1}" = "#" ] && continue
  args[$name]="$a"
done < data/golden/cases.tsv

run_case() {  # run_case NAME OUT [extra --set ...]
  local name=$1 out=$2; shift 2
  # shellcheck disable=SC2086
  "$hopper" run ${args[$name]} "$@" --threads 1 --no-snapshots --quiet --out "$out" > "$out.log" 2>&1
}
set_for() {  # the tolerance set for comparing RUN with the golden of NAME
  local name=$1 run=$2
  if [ "$(build_of "data/golden/$name")" = "$(build_of "$run")" ]; then echo data/tolerances/identical.toml
  elif [ -e "data/golden/$name/tolerances.toml" ]; then echo "data/golden/$name/tolerances.toml"
  else echo data/tolerances/regression.toml; fi
}

for name in two_grains dem_short box2d_short clog_short; do
  run_case "$name" "$tmp/$name" && ok || { bad "$name: hopper run failed"; tail -3 "$tmp/$name.log"; continue; }
  if [ -n "${HOPPER_REGEN_GOLDEN:-}" ]; then
    mkdir -p "data/golden/$name" && rm -f "data/golden/$name/results.json" "data/golden/$name/fields.bin"
    cp "$tmp/$name/results.json" "data/golden/$name/"
    [ -e "$tmp/$name/fields.bin" ] && cp "$tmp/$name/fields.bin" "data/golden/$name/"
    echo "regenerated data/golden/$name"
    continue
  fi
  set=$(set_for "$name" "$tmp/$name")
  "$hopper" compare "data/golden/$name" "$tmp/$name" --tolerances "$set" > "$tmp/$name.cmp" 2>&1
  rc=$?
  # A golden made from other case arguments (cases.tsv changed since) is stale, not a regression.
  stale=$(grep -E "^differs: [a-z_]+\.[a-z_.]+: " "$tmp/$name.cmp" | head -3)
  [ -z "$stale" ] || { bad "data/golden/$name is stale (its scene is not cases.tsv's): regenerate it (HOPPER_REGEN_GOLDEN=1)"; echo "$stale"; }
  [ "$rc" = 0 ] && ok || { bad "$name differs from its golden under $set (exit $rc)"; grep FAIL "$tmp/$name.cmp" | head -5; }
  [ "$set" = data/tolerances/identical.toml ] && echo "$name: bit-identical to data/golden/$name (same build)" \
    || echo "$name: golden made by another build ($(build_of "data/golden/$name")): compared under $set"
  # A plain `hopper compare GOLDEN RUN` of the rerun: the golden's own set, and it passes.
  if [ -e "data/golden/$name/tolerances.toml" ]; then
    "$hopper" compare "data/golden/$name" "$tmp/$name" > "$tmp/$name.own" 2>&1
    rc=$?
    [ "$rc" = 0 ] && head -1 "$tmp/$name.own" | grep -qF "tolerances: data/golden/$name/tolerances.toml (A is a golden" && ok ||
      { bad "$name: a rerun does not pass its golden's own set by default (exit $rc)"; head -1 "$tmp/$name.own"; grep FAIL "$tmp/$name.own" | head -3; }
  fi
done
[ -n "${HOPPER_REGEN_GOLDEN:-}" ] && { finish; exit; }

# 1 % on a force term. E x 1.01 scales the Hertz normal force at a given overlap by exactly
# 1.01 (F = (4/3) E* sqrt(R) delta^1.5; the tangential stiffness and the damping follow);
# mu x 1.01 raises the Coulomb cap of the tangential force by 1 %.
E=$("$hopper" params | sed -n 's/^material.youngs_modulus_pa = \([^ ]*\) .*/\1/p')
mu=$("$hopper" params | sed -n 's/^material.friction = \([^ ]*\) .*/\1/p')
E1=$($py -c "print(repr(float('$E') * 1.01))"); mu1=$($py -c "print(repr(float('$mu') * 1.01))")
flowing() {  # flowing RUN LABEL: the outlet flow well away from zero (no sample at 0, mean > 5 stderr)
  $py - "$1/results.json" "$2" <<'EOF' && ok || bad "$2: the flow is not well away from zero (a golden at the edge of clogging)"
import json, sys
f = json.load(open(sys.argv[1]))["measurements"]["outlet_flow"]
e, s = f["estimates"]["flow_rate"], f["series"]["flow_rate"]["values"]
zeros = sum(1 for x in s if x == 0)
print(f"{sys.argv[2]}: flow rate {e['mean']:.2f} +- {e['stderr']:.2f} m_S/s, {zeros} of {len(s)} samples at zero")
assert zeros == 0 and e["mean"] > 5 * e["stderr"], (zeros, e)
EOF
}
flowing "$tmp/dem_short" "dem_short"
perturbed() {  # perturbed NAME LABEL --set ...: fails under identical.toml; judged by the golden's own set
  local name=$1 label=$2; shift 2
  run_case "$name" "$tmp/${name}_$label" "$@" || { bad "$name $label: run failed"; return; }
  # A 1 % change moves dem_short smoothly, not across a clog (the golden and the change both flow).
  [ "$name" = dem_short ] && flowing "$tmp/${name}_$label" "$name with $label"
  # A golden with its own tolerances.toml is judged by it by default: no --tolerances needed
  # (before issue 23 a --set's new scene hash chose timestep.toml, which judged nothing).
  # Its verdict: FAIL where the set sees a 1 % change (sees_1pct), else judged (exit 0 or 1,
  # never 3, NOTHING JUDGED): a chaotic discharge's set is for another build's trajectory,
  # which a 1 % change moves less than; identical.toml below is the check that sees it.
  if [ -e "data/golden/$name/tolerances.toml" ]; then
    "$hopper" compare "data/golden/$name" "$tmp/${name}_$label" > "$tmp/p.cmp" 2>&1
    rc=$?
    head -1 "$tmp/p.cmp" | grep -qF "tolerances: data/golden/$name/tolerances.toml (A is a golden" && ok ||
      { bad "$name with $label: the golden's own set not chosen by default"; head -1 "$tmp/p.cmp"; }
    if [[ " ${sees_1pct[*]} " == *" $name "* ]]; then
      [ "$rc" = 1 ] && ok || { bad "$name with $label: plain 'hopper compare' exit $rc (wanted 1: FAIL under the golden's own set)"; head -4 "$tmp/p.cmp"; }
    else
      [ "$rc" = 0 ] || [ "$rc" = 1 ] && [ "$(grep -cE ' (PASS|FAIL) \(' "$tmp/p.cmp")" -ge 3 ] && ok ||
        { bad "$name with $label: its own set judged nothing (exit $rc)"; tail -2 "$tmp/p.cmp"; }
      echo "$name with $label under its own set: $(tail -1 "$tmp/p.cmp")"
      # It moves smoothly: the flow rate changes within its errors (Welch), not across a clog.
      [ "$name" = dem_short ] && { grep -E "^outlet_flow.flow_rate \[" "$tmp/p.cmp" | grep -q PASS && ok ||
        { bad "$name with $label: the flow rate moved beyond its errors"; grep -E "^outlet_flow.flow_rate" "$tmp/p.cmp"; }; }
    fi
  fi
  for set in data/tolerances/identical.toml "$( [ -e data/golden/$name/tolerances.toml ] && echo data/golden/$name/tolerances.toml || echo data/tolerances/regression.toml)"; do
    [ "$set" = "data/golden/$name/tolerances.toml" ] && [[ " ${sees_1pct[*]} " != *" $name "* ]] && continue  # judged above
    "$hopper" compare "data/golden/$name" "$tmp/${name}_$label" --tolerances "$set" > "$tmp/p.cmp" 2>&1
    rc=$?
    [ "$rc" = 1 ] && ok || { bad "$name with $label passed $set (exit $rc): the golden test cannot see a 1 % force change"; continue; }
    echo "$name with $label fails under $set: $(grep -c FAIL "$tmp/p.cmp") metrics, e.g. $(grep -m1 FAIL "$tmp/p.cmp" | tr -s ' ' | cut -c1-110)"
  done
}
# The goldens whose own set sees a 1 % force change across builds: a single collision is not
# chaotic (two_grains: every sample to 1e-9). The discharges are: their sets judge another
# build's trajectory statistically (data/golden/*/tolerances.toml say why).
sees_1pct=(two_grains)
perturbed two_grains E+1% --set "material.youngs_modulus_pa=$E1"
perturbed dem_short E+1% --set "material.youngs_modulus_pa=$E1"
perturbed dem_short mu+1% --set "material.friction=$mu1"
perturbed box2d_short mu+1% --set "material.friction=$mu1"
perturbed clog_short E+1% --set "material.youngs_modulus_pa=$E1"
finish
