#!/bin/sh
# tests/auto.sh STICKSLIP: the smooth model's whole cycle branches
# (kappa_p = 50, kappa_i = 750, J_T = 500) by stickslip against AUTO-07p on
# the same rotating-frame ODE (tests/auto/ss.f90), by collocation at
# NTST = 400 (beta_v, Omega_0) and 800 (W), NCOL = 4:
#   beta_v:  Hopf 37.2505 -> fold 258.941 -> down to beta_v = 0;
#   Omega_0: Hopf 23.0621 -> fold 93.930 -> down to Omega_0 = 1 (12 folds);
#   W:       from 1e5 up to 1.4e6 (seven fold pairs).
# Points are compared at stickslip's own parameter values: about a hundred
# of its rows on each branch are handed to AUTO as UZR values, AUTO stops
# at each crossing of each (within 1e-10; ss.auto moves its point onto the
# value along its own tangent), and a row is matched to AUTO's stop on the
# same monotone piece (the same number of folds passed), so that nothing is
# interpolated and the folds cause no ambiguity.  compare.awk says what is
# asserted: Hopf and fold parameters to 1e-8 relative, periods and max
# theta_dot to 1e-7, the largest multiplier's modulus to 1e-6 where AUTO's
# are reliable.  AUTO's own accuracy, measured by tests/auto/accuracy.sh
# (tests/auto/README.md), is inside these tolerances: NTST 400 against 800,
# the Hopf points and every fold the same 11 printed digits (folds
# converged by a fold-continuation step, ss.auto), periods within 2.7e-9
# and max theta_dot within 9.3e-9 (Omega_0 = 1.6, in the fold cascade;
# beta_v 4e-11), multipliers the same six printed digits except on
# Omega_0 < 2.7 (up to 5.7e-5 apart), where they are not compared.
# Against today's stickslip (shooting) on what it reaches: Hopf points
# 1.3e-11 and 2.9e-12, all 14 folds in W 3.8e-11 (periods 1.6e-11),
# periods 8.5e-11, max theta_dot 1.7e-9, multipliers within AUTO's
# rounding.  Run time: AUTO about 70 s of CPU (W at NTST 800 most of it),
# plus stickslip's branches.  No reference data is committed: AUTO runs
# here, at the parameter values stickslip chose.
# A branch that stickslip does not follow whole (to the interval's end, with
# all its folds) is a failure named as such; SS_AUTO_ALLOW_PARTIAL=1 compares
# what it computed instead (for work on the solver, never in make check).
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
rm -f "$dir/notwhole"
partial=${SS_AUTO_ALLOW_PARTIAL:-0}
S="$bin continue --model smooth -s kappa_p=50 -s kappa_i=750"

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
        echo "auto.sh: stickslip's $name branch is not whole: it ends at ${last:-(no point)} (exit $st), not at $end: $(tail -1 "$dir/$name.err")"
        echo "$name" >>"$dir/notwhole"
        [ "$partial" = 1 ] || fail=1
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

# AUTO: beta_v and Omega_0 at NTST 400, W at 800 (at 400 AUTO stops at
# W = 1.309e6, before the seventh fold pair)
cp "$here/auto/ss.f90" "$here/auto/c.ss_eq" "$here/auto/c.ss_po" "$here/auto/ss.auto" "$dir/"
(cd "$dir" && OMP_NUM_THREADS=1 SS_UZ_DIR=. SS_NTST=400 SS_BRANCHES="beta_v Omega_0" \
    auto-07p ss.auto >auto.log 2>&1 && mv auto.tsv auto1.tsv &&
    OMP_NUM_THREADS=1 SS_UZ_DIR=. SS_NTST=800 SS_BRANCHES="W" SS_W_END=1.4e6 \
    auto-07p ss.auto >>auto.log 2>&1 && cat auto1.tsv auto.tsv >auto.all) || {
    echo "auto.sh: FAIL: AUTO did not run:"; tail -20 "$dir/auto.log"; exit 1; }
for name in beta_v Omega_0 W; do
    mlo=-1e300
    [ $name = Omega_0 ] && mlo=2.7
    awk -v br=$name -v mlo=$mlo -v partial="$partial" -f "$here/auto/compare.awk" "$dir/auto.all" \
        "$dir/uz.$name" "$dir/$name.rows" || fail=1
done
if [ $fail = 0 ] && [ "$partial" = 1 ] && grep -q . "$dir/notwhole" 2>/dev/null; then
    echo "auto.sh: PARTIAL: stickslip agrees with AUTO where it went, but did not follow every branch whole"
elif [ $fail = 0 ]; then
    echo "auto.sh: OK"
fi
exit $fail
