#!/bin/sh
# tests/auto/shoot.sh STICKSLIP NAME TABLE PARAM: the third method at one
# row of `stickslip continue --model smooth --param NAME` (TABLE, kappa_p =
# 50, kappa_i = 750): the cycle at NAME = PARAM (the row's first column, as
# printed) converged again by shooting (Newton on the section map from the
# row's section state), the variational equations alongside, GSL rk8pd at
# rtol = atol = 1e-13.  Prints its period, max theta_dot and largest
# multiplier's modulus; nothing (exit 1) where the row is not in TABLE or
# shooting does not converge.  auto.sh uses it to decide the values where
# stickslip and AUTO-07p disagree; monodromy.sh is the same over a table.
set -u
bin=$1 name=$2 table=$3 p=$4
set -- $(awk -F'\t' -v p="$p" '
    /^#/ { sub(/^#/, ""); for (i = 1; i <= NF; i++) c[$i] = i; next }
    $1 == p && $c["label"] == "-" { print $c["x1"], $c["x2"], $c["x3"]; exit }' "$table")
[ $# = 3 ] || exit 1
om=13.09
[ "$name" = Omega_0 ] && om=$p
ad=$(awk -v a="$2" -v b="$om" 'BEGIN { printf "%.17g", a + b }')
"$bin" orbit --model smooth -s kappa_p=50 -s kappa_i=750 -s "$name=$p" \
    --method shooting --rtol 1e-13 --atol 1e-13 --guess="$1,$ad,$3" --json 2>/dev/null |
    python3 -c 'import json, sys
d = json.load(sys.stdin)
print("%.17g %.17g %.17g" % (d["period"], d["max_theta_dot"], max(m["abs"] for m in d["multipliers"])))'
