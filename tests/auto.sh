#!/bin/sh
# tests/auto.sh STICKSLIP: the smooth model's whole cycle branches
# (kappa_p = 50, kappa_i = 750, J_T = 500) by stickslip (continue --model
# smooth --mesh-tol 1e-5) against AUTO-07p on the same
# rotating-frame ODE (tests/auto/ss.f90) by collocation, NCOL = 4:
#   beta_v:  Hopf 37.2505 -> fold 258.941 -> down to beta_v = 0;
#   Omega_0: Hopf 23.0621 -> fold 93.930 -> down to Omega_0 = 1 (12 folds);
#   W:       from 1e5 up to 1.4e6 (seven fold pairs).
# AUTO runs each branch twice, at NTST 800 (the reference) and 400 (the
# check of its multipliers); at 400 its W branch stops at 1.309e6.
# Points are compared at stickslip's own parameter values: up to 80 of its
# rows on each branch are handed to AUTO as UZR values, AUTO stops at each
# crossing of each, and a row is matched to AUTO's stop on the same
# monotone piece (the same number of folds passed), so that nothing is
# interpolated and the folds cause no ambiguity (ss.auto says how AUTO's
# folds are counted and converged).  tests/auto/compare.awk says what is
# asserted: Hopf and fold parameters to 1e-8 relative, periods and max
# theta_dot to 1e-7, the largest multiplier's modulus to 1e-6 where AUTO's
# is reliable (its NTST 400 and 800 runs agree); 50 or more points on each
# branch.  No reference data is committed: AUTO runs here, at the
# parameter values stickslip chose.  tests/auto/README.md has the figures.
# Run time: about 2 min of CPU (AUTO's W branch at NTST 800 most of it).
# A branch that stickslip does not follow whole (to the interval's end,
# with all its folds) is a failure named as such.
# Skipped (exit 0, with a note) when auto-07p or gfortran is not installed.
set -u
bin=${1:-build/stickslip}
case $bin in /*) ;; *) bin=$PWD/$bin ;; esac
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v auto-07p >/dev/null 2>&1 || ! command -v gfortran >/dev/null 2>&1; then
    echo "auto.sh: SKIP: auto-07p and gfortran are needed (apt-get install auto-07p gfortran)"
    exit 0
fi
# SS_AUTO_KEEP=DIR keeps the runs' files in DIR (for work on the test)
if [ -n "${SS_AUTO_KEEP:-}" ]; then
    dir=$SS_AUTO_KEEP; mkdir -p "$dir" || exit 1
else
    dir=$(mktemp -d) || exit 1
    trap 'rm -rf "$dir"' EXIT
fi
fail=0
# --mesh-tol 1e-5, not the default 1e-3: at 1e-3 stickslip's periods are
# off by up to 1.7e-7 relative and max theta_dot by 3.4e-7 in the Omega_0
# fold cascade (2.65) and between W's seventh fold pair (1.3259e6), and
# multipliers next to folds by up to 8e-5 (tests/auto/README.md)
S="$bin continue --model smooth -s kappa_p=50 -s kappa_i=750 --mesh-tol 1e-5"

# stickslip's branches: NAME FROM TO END [options]; whole means that the
# last point is at END (the Hopf branches come back to FROM)
branch() {
    name=$1 from=$2 to=$3 end=$4; shift 4
    $S --param "$name" --from "$from" --to "$to" "$@" >"$dir/$name.tsv" 2>"$dir/$name.err"
    st=$?
    awk -v br="$name" -f "$here/auto/rows.awk" "$dir/$name.tsv" >"$dir/$name.rows"
    last=$(awk -F'\t' 'END { print $4 }' "$dir/$name.rows")
    whole=$(awk -v a="$last" -v b="$end" 'BEGIN { d = a - b; d = d < 0 ? -d : d
            b = b < 0 ? -b : b; print (a != "" && d <= 1e-9 * (b > 1 ? b : 1)) }')
    if [ $st -ne 0 ] || [ "$whole" != 1 ]; then
        echo "auto.sh: FAIL: stickslip's $name branch is not whole: it ends at ${last:-(no point)} (exit $st), not at $end: $(tail -1 "$dir/$name.err")"
        fail=1
    fi
    # at most 80 regular rows, evenly by index, and the last (AUTO reads
    # a UZR list of some hundred values as a bad line of its c. file)
    awk -F'\t' '$2 == "pt" { n++; p[n] = $4 }
        END { k = n > 80 ? int((n + 79) / 80) : 1
              for (i = k; i <= n; i += k) print p[i]; if (n % k) print p[n] }' \
        "$dir/$name.rows" | sort -u >"$dir/uz.$name"
}
branch beta_v 0 300 0 --start hopf
branch Omega_0 1 100 1 --start hopf
branch W 1e5 1.4e6 1.4e6
for p in beta_v:0:100 Omega_0:13.09:100; do
    name=${p%%:*} r=${p#*:}
    $S --param "$name" --branch equilibrium --from "${r%:*}" --to "${r#*:}" \
        --max-points 20 2>/dev/null | awk -v br="$name" -f "$here/auto/rows.awk" |
        awk -F'\t' '$2 == "hopf"' >>"$dir/$name.rows"
done

# AUTO at NTST 800 and 400, one thread (Debian's build spins two)
for n in 800 400; do
    mkdir -p "$dir/$n" &&
    cp "$here/auto/ss.f90" "$here/auto/c.ss_eq" "$here/auto/c.ss_po" "$here/auto/ss.auto" "$dir/$n/" &&
    (cd "$dir/$n" && OMP_NUM_THREADS=1 SS_UZ_DIR=.. SS_NTST=$n SS_W_END=1.4e6 \
        auto-07p ss.auto >auto.log 2>&1) || {
        echo "auto.sh: FAIL: AUTO did not run at NTST $n:"; tail -20 "$dir/$n/auto.log"; exit 1; }
done
: >"$dir/disputes"
for name in beta_v Omega_0 W; do
    awk -v br=$name -v disp="$dir/disputes" -f "$here/auto/compare.awk" "$dir/800/auto.tsv" \
        "$dir/400/auto.tsv" "$dir/uz.$name" "$dir/$name.rows" || fail=1
done
# A point's value outside its tolerance of AUTO's is decided by a third
# method, the cycle by shooting with the variational equations (rk8pd at
# 1e-13, tests/auto/shoot.sh): stickslip must be within the same tolerance
# of it, or the row fails; no row is left out.  AUTO has been the side off
# so (tests/auto/README.md): max theta_dot 4e-5 from the Omega_0 fold,
# where the state's slope 1/sqrt(mu_fold - mu) amplifies a discretisation
# error that moves the fold, and multipliers on the W branch where AUTO's
# NTST 400 and 800 runs print the same wrong six digits.
while IFS='	' read -r br q p pc v a tol; do
    set -- $(sh "$here/auto/shoot.sh" "$bin" "$br" "$dir/$br.tsv" "$p")
    if [ $# != 3 ]; then
        echo "auto.sh: FAIL: $br: $q at $p (piece $pc): stickslip $v, AUTO $a, and shooting did not converge"
        fail=1; continue
    fi
    case $q in period) x=$1 ;; max_theta_dot) x=$2 ;; *) x=$3 ;; esac
    awk -v br="$br" -v q="$q" -v p="$p" -v pc="$pc" -v v="$v" -v a="$a" -v x="$x" -v tol="$tol" 'BEGIN {
        ds = v - x; ds = ds < 0 ? -ds : ds; da = a - x; da = da < 0 ? -da : da; ax = x < 0 ? -x : x
        ok = ds <= tol * ax
        printf "auto.sh: %s%s: %s at %s (piece %d): stickslip %.17g, AUTO %s, shooting %.17g: stickslip off by %.1e, AUTO by %.1e\n",
            ok ? "" : "FAIL: ", br, q, p, pc, v, a, x, ds / ax, da / ax
        exit !ok }' || fail=1
done <"$dir/disputes"
[ $fail = 0 ] && echo "auto.sh: OK"
exit $fail
