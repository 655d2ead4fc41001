#!/bin/sh
# tests/bench/continuation.sh STICKSLIP [ROUNDS]: the whole beta_v branch of
# the smooth model's cycles (kappa_p = 50, kappa_i = 750, J_T = 500: the
# Hopf point 37.2505, the fold 258.941, the stable side down to beta_v = 0)
# by stickslip and by AUTO-07p (tests/auto/bench.auto, its fold converged by
# one fold-continuation step), in turns, ROUNDS times (default 3).  Both
# sides at the same discretisation, NTST = 50 intervals, NCOL = 4 Gauss
# points, the mesh re-equidistributed at a fixed NTST (stickslip --ntst 50
# --mesh-tol 0: each step's mesh for its prediction, which costs no solve;
# AUTO IAD = 3: every 3 points), Newton to 1e-10: the
# smallest NTST (in steps of 5) that puts AUTO's fold within 1e-8 of the
# converged value; stickslip's fold is within at NTST 45 already, and one
# run of each side at 45 is shown.  stickslip with its defaults (NTST 100,
# raised where its error estimate asks) is timed too, not in the headline.
# Each side's CPU seconds (user + system of the child and its descendants,
# getrusage) are the median of the rounds.  Both run single-threaded (OMP_NUM_THREADS=1:
# Debian's AUTO is built with OpenMP, and its two threads spin: 20 times
# the CPU on this 2-core machine).  AUTO's time includes its Python
# driver's start; its cost alone (an empty script) is printed, and the
# headline's ratio leaves it out, in AUTO's favour.  Each side's fold is
# checked against AUTO's at NTST 800 (converged to 11 digits), to 1e-8.
# A stickslip branch that is not whole (not to beta_v = 0 through the fold)
# is a named failure, exit 1, and no ratio is printed.
set -u
bin=${1:-build/stickslip}; rounds=${2:-3}
case $bin in /*) ;; *) bin=$PWD/$bin ;; esac
here=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v auto-07p >/dev/null 2>&1 || ! command -v gfortran >/dev/null 2>&1; then
    echo "continuation: SKIP: auto-07p and gfortran are needed"; exit 0
fi
dir=$(mktemp -d) || exit 1
trap 'rm -rf "$dir"' EXIT
cp "$here/auto/ss.f90" "$here/auto/c.ss_eq" "$here/auto/c.ss_po" "$here/auto/bench.auto" "$dir/"
export OMP_NUM_THREADS=1
cpu="python3 $here/bench/cputime.py"
a() { (cd "$dir" && env SS_MODE="$1" SS_NTST="$2" $cpu "$3" "$3.err" auto-07p bench.auto); }
a compile 50 compile.out >/dev/null
ref=$(a run 800 ref.out) && set -- $(awk '$1 == "fold" { print $2, $3 }' "$dir/ref.out") && [ $# = 2 ] || {
    echo "continuation: FAIL: AUTO at NTST 800 did not run"; tail "$dir/ref.out.err"; exit 1; }
fref=$1 tref=$2
# ss NAME [OPTIONS]: the branch by stickslip into $dir/NAME.tsv
ss() {
    n=$1; shift
    $cpu "$dir/$n.tsv" "$dir/$n.err" "$bin" continue --model smooth --start hopf \
        --param beta_v --from 0 --to 300 -s kappa_p=50 -s kappa_i=750 "$@"
}
: >"$dir/times"
i=0
while [ $i -lt "$rounds" ]; do
    i=$((i + 1))
    s=$(ss ss --ntst 50 --mesh-tol 0)
    d=$(ss def)
    t=$(a run 50 auto.out)
    e=$(a empty 50 empty.out)
    echo "$s $t $e $d" >>"$dir/times"
done
ss s45 --ntst 45 --mesh-tol 0 >/dev/null
a run 45 auto45.out >/dev/null
# a stickslip branch: its points, folds, first fold (beta_v, period), end
sbranch() {
    awk -F'\t' '/^#/ { next } { n++; last = $1 } $7 == "fold" { nf++; if (nf == 1) { f = $1; fp = $2 } }
        END { print n + 0, nf + 0, (f == "" ? "-" : f), (fp == "" ? "-" : fp), (last == "" ? "-" : last) }' "$1"
}
abranch() {
    awk '$1 == "points" { n = $2 } $1 == "folds" { nf = $2 } $1 == "fold" { f = $2; p = $3 } $1 == "end" { e = $2 }
        END { print n + 0, nf + 0, (f == "" ? "-" : f), (p == "" ? "-" : p), (e == "" ? "-" : e) }' "$1"
}
set -- $(sbranch "$dir/ss.tsv")
sn=$1 snf=$2 sfold=$3 sper=$4 send=$5
set -- $(sbranch "$dir/def.tsv")
dn=$1 dnf=$2 dfold=$3 dper=$4 dend=$5
set -- $(sbranch "$dir/s45.tsv")
s45=$3
set -- $(abranch "$dir/auto.out")
an=$1 anf=$2 afold=$3 aper=$4 aend=$5
set -- $(abranch "$dir/auto45.out")
a45=$3
med() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
scpu=$(awk '{ print $1 }' "$dir/times" | med)
acpu=$(awk '{ print $3 }' "$dir/times" | med)
ecpu=$(awk '{ print $5 }' "$dir/times" | med)
dcpu=$(awk '{ print $7 }' "$dir/times" | med)
sst=$(awk '{ print $2, $8 }' "$dir/times" | tr ' ' '\n' | sort -u | tr '\n' ' ')
awk -v fref="$fref" -v tref="$tref" -v rounds="$rounds" \
    -v sn="$sn" -v snf="$snf" -v sfold="$sfold" -v sper="$sper" -v send="$send" -v scpu="$scpu" \
    -v dn="$dn" -v dnf="$dnf" -v dfold="$dfold" -v dper="$dper" -v dend="$dend" -v dcpu="$dcpu" \
    -v s45="$s45" -v a45="$a45" \
    -v an="$an" -v anf="$anf" -v afold="$afold" -v aper="$aper" -v aend="$aend" -v acpu="$acpu" -v ecpu="$ecpu" '
function abs(x) { return x < 0 ? -x : x }
function rel(x, y) { return abs(x - y) / abs(y) }
function err(x) { return x == "-" ? "-" : sprintf("%.1e", rel(x, fref)) }
BEGIN {
    printf "# the whole beta_v branch (Hopf, fold, down to beta_v = 0), CPU seconds, median of %d\n", rounds
    printf "#side\tsettings\tpoints\tfolds\tend\tfold\tfold_rel_err\tperiod_rel_err\tcpu_s\ts_per_point\n"
    printf "stickslip\tNTST=50 NCOL=4 (--ntst 50 --mesh-tol 0)\t%d\t%d\t%s\t%s\t%s\t%s\t%.3f\t%.2e\n", sn, snf, send, sfold,
        err(sfold), sper == "-" ? "-" : sprintf("%.1e", rel(sper, tref)), scpu, sn ? scpu / sn : 0
    printf "AUTO-07p\tNTST=50 NCOL=4\t%d\t%d\t%s\t%s\t%.1e\t%.1e\t%.3f\t%.2e\n", an, anf, aend, afold,
        rel(afold, fref), rel(aper, tref), acpu, acpu / an
    printf "AUTO-07p\tits Python driver alone\t-\t-\t-\t-\t-\t-\t%.3f\t-\n", ecpu
    printf "stickslip\tdefaults (NTST 100, raised by its estimate)\t%d\t%d\t%s\t%s\t%s\t%s\t%.3f\t%.2e\n", dn, dnf, dend, dfold,
        err(dfold), dper == "-" ? "-" : sprintf("%.1e", rel(dper, tref)), dcpu, dn ? dcpu / dn : 0
    printf "# at NTST 45 (one run each): stickslip fold %s (%s from the reference), AUTO %s (%s)\n", s45, err(s45), a45, err(a45)
    printf "# fold reference: AUTO at NTST 800, beta_v %s, period %s\n", fref, tref
    why = ""
    if (snf < 1 || sfold == "-") why = why " no fold;"
    else if (rel(sfold, fref) > 1e-8) why = why sprintf(" its fold %s is %.1e from the converged %s;", sfold, rel(sfold, fref), fref)
    if (send == "-" || abs(send) > 1e-9) why = why sprintf(" it ends at beta_v = %s, not 0;", send)
    if (dnf < 1 || dfold == "-" || rel(dfold, fref) > 1e-8 || dend == "-" || abs(dend) > 1e-9)
        why = why sprintf(" with its defaults: fold %s, end %s;", dfold, dend)
    if (anf < 1 || rel(afold, fref) > 1e-8 || abs(aend) > 1e-9) {
        printf "continuation: FAIL: AUTO at NTST 50: fold %s (%.1e from NTST 800), end %s\n", afold, rel(afold, fref), aend
        exit 1 }
    if (why != "") {
        printf "headline (continuation): NOT MEASURED: stickslip does not follow the whole beta_v branch:%s\n", why
        exit 1 }
    printf "headline (continuation): stickslip is %.2g times faster than AUTO-07p on the whole beta_v branch\n", (acpu - ecpu) / scpu
    printf "# (with AUTO'\''s Python driver counted: %.2g times)\n", acpu / scpu
}'
st=$?
[ "$sst" = "0 " ] || { echo "continuation: stickslip exit status $sst: $(tail -1 "$dir/ss.err")"; st=1; }
exit $st
