#!/bin/sh
# tests/auto/accuracy.sh N1 N2 [BRANCHES]: AUTO-07p's own accuracy on the
# branches of tests/auto.sh, its run at NTST = N1 against NTST = N2 at the
# same parameter values (a grid on each branch, every crossing), relative:
# the worst difference in period, max theta_dot and the largest multiplier's
# modulus, and each fold and Hopf point.  Not a test: it measures what
# tests/auto.sh may assert (tests/auto/README.md keeps the figures).
# BRANCHES: "beta_v Omega_0 W" by default; SS_W_END as for ss.auto.
set -u
n1=${1:?NTST 1}; n2=${2:?NTST 2}; branches=${3:-beta_v Omega_0 W}
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mktemp -d) || exit 1
trap 'rm -rf "$dir"' EXIT
seq 5 5 255 >"$dir/uz.beta_v"
{ seq 1.1 0.1 2.7; seq 3 1 93; } >"$dir/uz.Omega_0"
seq 110000 20000 9990000 >"$dir/uz.W"
for n in "$n1" "$n2"; do
    mkdir "$dir/$n" && cp "$here/ss.f90" "$here/c.ss_eq" "$here/c.ss_po" "$here/ss.auto" "$dir/$n/" &&
    (cd "$dir/$n" && OMP_NUM_THREADS=1 SS_NTST=$n SS_UZ_DIR=.. SS_BRANCHES="$branches" \
        auto-07p ss.auto >log 2>&1) || { echo "accuracy.sh: AUTO failed at NTST $n"; tail "$dir/$n/log"; exit 1; }
done
awk -F'\t' -v n1="$n1" -v n2="$n2" '
function abs(x) { return x < 0 ? -x : x }
function rel(x, y) { return abs(y) > 0 ? abs(x - y) / abs(y) : abs(x - y) }
FNR == 1 { f++ }
/^#/ { next }
{ k = $1 SUBSEP $2 SUBSEP $3 SUBSEP ($2 == "uz" ? sprintf("%.8g", $4) : "") }
f == 1 { P[k] = $4; T[k] = $5; M[k] = $6; U[k] = $7; if ($2 == "uz" && $4 > last[$1]) last[$1] = $4; next }
!(k in T) { if ($2 != "uz") printf "%s %s %d at NTST %s only: %s\n", $1, $2, $3, n2, $4; next }
$2 != "uz" { printf "%s %s %d: %s %s, relative %.1e, period %.1e\n", $1, $2, $3, P[k], $4, rel($4, P[k]), rel($5, T[k]); next }
{ n[$1]++; r = rel($5, T[k]); if (r > wt[$1]) { wt[$1] = r; at_t[$1] = $4 }
  r = rel($6, M[k]); if (r > wm[$1]) { wm[$1] = r; at_m[$1] = $4 }
  if ($7 != "-" && U[k] != "-") { r = rel($7, U[k]); if (r > 2e-6) printf "%s multiplier at %s (piece %d): %s %s (%.1e)\n", $1, $4, $3, U[k], $7, r } }
END { for (b in n) printf "%s: %d points (to %s): worst period %.1e at %s, max theta_dot %.1e at %s\n", b, n[b], last[b], wt[b], at_t[b], wm[b], at_m[b] }
' "$dir/$n1/auto.tsv" "$dir/$n2/auto.tsv"
