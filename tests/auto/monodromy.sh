#!/bin/sh
# tests/auto/monodromy.sh STICKSLIP NAME TABLE [EVERY]: a third method for
# the multipliers of the rows of `stickslip continue --model smooth
# --param NAME` (TABLE, kappa_p = 50, kappa_i = 750): at every EVERY-th
# regular row (default 10), the cycle converged again by shooting (Newton
# on the section map, from the row's section state) with the variational
# equations integrated by GSL rk8pd at rtol = atol = 1e-13, and its
# largest non-trivial multiplier's modulus set beside the row's.  Prints
#   param  row's max |multiplier|  shooting's  relative difference
# Not a test: it tells which of two collocation results is off
# (tests/auto/README.md keeps the figures).  Reliable where the
# multipliers are moderate (up to some 1e3: the section map's Newton
# converges and the variational integration keeps its digits).
set -u
bin=$1 name=$2 table=$3 every=${4:-10}
awk -F'\t' -v k="$every" '
    /^#/ { sub(/^#/, ""); for (i = 1; i <= NF; i++) c[$i] = i; next }
    $c["label"] == "-" && (n++ % k) == 0 {
        print $1, $c["max_abs_multiplier"], $c["x1"], $c["x2"], $c["x3"] }' "$table" |
while read -r p m x1 x2 x3; do
    om=13.09
    [ "$name" = Omega_0 ] && om=$p
    ad=$(awk -v a="$x2" -v b="$om" 'BEGIN { printf "%.17g", a + b }')
    s=$("$bin" orbit --model smooth -s kappa_p=50 -s kappa_i=750 -s "$name=$p" \
        --method shooting --rtol 1e-13 --atol 1e-13 --guess="$x1,$ad,$x3" --json 2>/dev/null |
        python3 -c 'import json, sys
d = json.load(sys.stdin)
print(d["period"], max(m["abs"] for m in d["multipliers"]))' 2>/dev/null)
    [ -n "$s" ] || { echo "$p $m - (shooting did not converge)"; continue; }
    echo "$p $m $s" | awk '{ d = $2 - $4; d = d < 0 ? -d : d
        printf "%.12g %.10g %.10g %.2e\n", $1, $2, $4, d / $4 }'
done
