#!/bin/sh
# tests/auto.sh STICKSLIP: the smooth model's Hopf point (equilibrium branch
# in beta_v) and the fold of the cycle branch, stickslip against AUTO-07p
# on the same rotating-frame ODE (tests/auto/ss.f90), relative: the Hopf
# point to 1e-7 (AUTO locates it to EPSS = 1e-8 in arclength, c.ss_eq), the
# fold's beta_v to 2e-9 (stationary there, so arclength errors enter
# squared; AUTO's Newton tolerance EPSL = 1e-9, c.ss_po) and its period to
# 1e-7 (linear in arclength, EPSS = 1e-6).  Measured: 4e-9, 2e-11, 8e-10.
# Skipped (exit 0, with a note) when auto-07p or gfortran is not installed.
# (The whole-branch comparison, tests/auto_branches.sh, is not yet part of
# make check: see tests/auto/README.md.)
set -u
bin=${1:-build/stickslip}
case $bin in /*) ;; *) bin=$PWD/$bin ;; esac
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v auto-07p >/dev/null 2>&1 || ! command -v gfortran >/dev/null 2>&1; then
    echo "auto.sh: SKIP: auto-07p and gfortran are needed (apt-get install auto-07p gfortran)"
    exit 0
fi
dir=$(mktemp -d) || exit 1
trap 'rm -rf "$dir"' EXIT
cp "$here/auto/points/ss.f90" "$here/auto/points/c.ss_eq" "$here/auto/points/c.ss_po" "$here/auto/points/ss.auto" "$dir/"
(cd "$dir" && auto-07p ss.auto >auto.log 2>&1) || {
    echo "auto.sh: FAIL: AUTO did not run:"; tail -20 "$dir/auto.log"; exit 1; }
ahopf=$(awk '$1 == "HOPF" {print $2; exit}' "$dir/auto.log")
afold=$(awk '$1 == "FOLD" {print $2; exit}' "$dir/auto.log")
aper=$(awk '$1 == "FOLD" {print $3; exit}' "$dir/auto.log")
set -- -s kappa_p=50 -s kappa_i=750 --model smooth --param beta_v
shopf=$("$bin" continue "$@" --from 0 --to 100 --branch equilibrium --max-points 11 |
        awk -F'\t' '$7 == "hopf" {print $1; exit}')
"$bin" continue "$@" --from 100 --to 300 --max-points 60 >"$dir/cyc.tsv" 2>/dev/null
sfold=$(awk -F'\t' '$7 == "fold" {print $1; exit}' "$dir/cyc.tsv")
sper=$(awk -F'\t' '$7 == "fold" {print $2; exit}' "$dir/cyc.tsv")
echo "auto.sh: Hopf beta_v: AUTO $ahopf stickslip $shopf"
echo "auto.sh: fold beta_v: AUTO $afold stickslip $sfold; period AUTO $aper stickslip $sper"
awk -v a="$ahopf" -v b="$shopf" -v c="$afold" -v d="$sfold" -v e="$aper" -v f="$sper" '
    function rel(x, y) { return (x - y) / y < 0 ? (y - x) / y : (x - y) / y }
    BEGIN { if (a == "" || b == "" || c == "" || d == "" || e == "" || f == "") exit 1
            exit !(rel(b, a) <= 1e-7 && rel(d, c) <= 2e-9 && rel(f, e) <= 1e-7) }' || {
    echo "auto.sh: FAIL: stickslip and AUTO disagree beyond 1e-7 (Hopf), 2e-9 (fold), 1e-7 (period)"; exit 1; }
echo "auto.sh: OK"
