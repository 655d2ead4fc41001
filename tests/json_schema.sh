#!/bin/sh
# tests/json_schema.sh BIN: every command's --json output, in each model
# and mode that writes one, against its definition in
# doc/stickslip.schema.json (tests/json_check.py, by Debian's
# python3-jsonschema).  One schema: an orbit's sequence and multipliers
# have the same names and types in orbit and continue.
S=${1:-build/stickslip}
dir=$(dirname "$0")
schema="$dir/../doc/stickslip.schema.json"
pass=0 fail=0
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }
G="-s kappa_p=50 -s kappa_i=750"
n=0
# check DEF WHAT CMD...: CMD --json must succeed and validate against DEF
check() {
    def=$1 what=$2; shift 2
    n=$((n + 1))
    "$S" "$@" --json >"$tmp/$n.json" 2>"$tmp/$n.err"
    st=$?
    if [ "$st" != 0 ] || [ ! -s "$tmp/$n.json" ]; then
        ko "$what: status $st"; return
    fi
    if python3 "$dir/json_check.py" "$schema" "$def" "$tmp/$n.json" \
        2>"$tmp/$n.why"; then ok; else ko "$what: $(head -3 "$tmp/$n.why")"; fi
}
check eig "eig" eig
check simulate "simulate" simulate --t-end 0.2
check simulate "simulate --events" simulate --events --t-end 10
check simulate "simulate smooth --stats" simulate --model smooth --events --stats --t-end 10
check poincare "poincare" poincare $G --returns 3
check poincare "poincare smooth" poincare --model smooth $G --returns 3
check orbit "orbit" orbit $G
check orbit "orbit --multiple 2" orbit $G --multiple 2
check orbit "orbit smooth" orbit --model smooth $G
check continue "continue" continue $G --param beta_v --from 50 --to 300
check continue "continue --switch" continue $G --param J_B --from 446 --to 1 --switch period-doubling
check continue "continue smooth" continue --model smooth $G --param beta_v --from 100 --to 300 --max-points 8
check continue "continue equilibrium" continue --model smooth $G --branch equilibrium --param beta_v --from 0 --to 100 --max-points 5
check compare "compare" compare --t-end 20
check curve "curve" curve grazing --x Omega_0:2:20 --y W:1e4:4e4 $G -s W=2e4 --max-points 3
# the shapes orbit and continue share are the same: the orbit's and the
# branch's first point's sequence and multipliers, key for key
python3 - "$tmp/7.json" "$tmp/10.json" <<'PY' && ok || ko "orbit and continue: the same sequence and multipliers"
import json, sys
o = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))["points"][0]
assert o["sequence"] == b["sequence"], (o["sequence"], b["sequence"])
assert [sorted(m) for m in o["multipliers"]] == [sorted(m) for m in b["multipliers"]]
assert [m["trivial"] for m in o["multipliers"]] == [m["trivial"] for m in b["multipliers"]]
PY
# the validator fails where it should: the old orbit's "trivial":"stick"
printf '%s\n' '{"period":1,"stick_duration":1,"sequence":["stick"],"max_theta_dot":1,"multipliers":[{"re":0,"im":0,"abs":0,"trivial":"stick"}],"stable":true,"returns":1,"section_state":[0,0,0],"newton_iterations":1,"residual":0}' >"$tmp/bad.json"
python3 "$dir/json_check.py" "$schema" orbit "$tmp/bad.json" 2>/dev/null && ko "validator: accepts a string trivial" || ok
echo "json_schema: $pass passed, $fail failed"
[ "$fail" = 0 ]
