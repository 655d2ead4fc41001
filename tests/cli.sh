#!/bin/sh
# tests/cli.sh CLI: the command-line contract (names, columns, exit
# statuses, bad input).  Prints "N passed, M failed".
S=${1:-build/stickslip}
pass=0 fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect_status STATUS CMD...: exit status, and for 2 nothing on stdout and a
# message on stderr.
expect_status() {
    want=$1; shift
    "$@" >"$tmp/out" 2>"$tmp/err"; got=$?
    if [ "$got" != "$want" ]; then ko "status $got != $want: $*"; return; fi
    if [ "$want" = 2 ]; then
        [ -s "$tmp/out" ] && { ko "stdout not empty: $*"; return; }
        [ -s "$tmp/err" ] || { ko "no message: $*"; return; }
    fi
    ok
}
# expect_message TEXT CMD...: stderr names the input.
expect_message() {
    text=$1; shift
    "$@" >/dev/null 2>"$tmp/err"
    grep -q -- "$text" "$tmp/err" && ok || ko "message lacks '$text': $*"
}

expect_status 0 $S --help
expect_status 0 $S --version
expect_status 0 $S eig --help
expect_status 0 $S simulate --help
expect_status 2 $S
expect_status 2 $S nosuchcommand
expect_status 2 $S simulate -s nosuch=1
expect_message nosuch $S simulate -s nosuch=1
expect_status 2 $S simulate -s J_T=-5
expect_message J_T $S simulate -s J_T=-5
expect_status 2 $S simulate -s k=abc
expect_status 2 $S simulate -s k=nan
expect_status 2 $S simulate -s W=1e309
expect_status 2 $S simulate -s S_f=0.01
expect_message S_f $S simulate -s S_f=0.01
expect_status 2 $S simulate -s beta_v=-1
expect_status 2 $S simulate --ic 1,2,3
expect_status 2 $S simulate --ic 1,2,3,x
expect_status 2 $S simulate --rule sometimes
expect_status 2 $S simulate --model magic
expect_status 2 $S simulate --t-end -1
expect_status 2 $S simulate --dt-out 0
expect_status 2 $S simulate --bogus
expect_status 2 $S simulate --params /nonexistent/file
expect_message /nonexistent/file $S simulate --params /nonexistent/file
expect_status 2 $S simulate -o /nonexistent/dir/out.tsv
printf 'kappa_p = 50\nnot a line\n' >"$tmp/bad.par"
expect_status 2 $S eig --params "$tmp/bad.par"
expect_message ':2:' $S eig --params "$tmp/bad.par"

# Tables: one '#' header naming the columns, then tab-separated rows.
$S simulate --t-end 1 --dt-out 0.5 >"$tmp/sim" 2>/dev/null
head -1 "$tmp/sim" | grep -q '^#t	alpha	alpha_dot	theta	theta_dot	u	phase$' && ok || ko "simulate header"
[ "$(grep -vc '^#' "$tmp/sim")" = 3 ] && ok || ko "simulate rows at 0, 0.5, 1"
$S simulate --events --t-end 10 >"$tmp/ev" 2>/dev/null
head -1 "$tmp/ev" | grep -q '^#t	from	to	u$' && ok || ko "events header"
awk 'NR==2 && $2=="stick" && $3=="slip+" {f=1} END{exit !f}' "$tmp/ev" && ok || ko "first event stick -> slip+"
$S eig >"$tmp/eig" 2>/dev/null
[ "$(grep -vc '^#' "$tmp/eig")" = 4 ] && ok || ko "eig has four roots"
# JSON: one document, with the contract's keys.
$S eig --json | grep -q '"eigenvalues":\[{"re":' && ok || ko "eig json"
$S simulate --json --events --t-end 10 | grep -q '"events":\[{"t":[-0-9.e]*,"from":"stick","to":"slip+","u":' && ok || ko "events json"
# -o writes atomically: the file appears complete, no temporary is left.
$S simulate --t-end 2 -o "$tmp/o.tsv" && cmp -s "$tmp/o.tsv" "$($S simulate --t-end 2 >"$tmp/o2.tsv"; echo "$tmp/o2.tsv")" && ok || ko "-o output"
[ -z "$(ls "$tmp" | grep '\.tmp\.')" ] && ok || ko "temporary left behind"
# -s and --params agree.
printf '# gains\nkappa_p = 50\nkappa_i=750 # integral\n' >"$tmp/p.par"
a=$($S simulate --events --t-end 20 --params "$tmp/p.par" | md5sum)
b=$($S simulate --events --t-end 20 -s kappa_p=50 -s kappa_i=750 | md5sum)
[ "$a" = "$b" ] && ok || ko "--params equals -s"

# Cycles: poincare, orbit, continue (J_T = 500, kappa_p = 50, kappa_i = 750).
G="-s J_T=500 -s kappa_p=50 -s kappa_i=750"
$S poincare $G --returns 4 >"$tmp/pc" 2>/dev/null
head -1 "$tmp/pc" | grep -q '^#n	t	tau	alpha_dev	alpha_dot	theta_dev$' && ok || ko "poincare header"
[ "$(grep -vc '^#' "$tmp/pc")" = 4 ] && ok || ko "poincare rows"
$S orbit $G --json >"$tmp/orb" 2>/dev/null
grep -q '"period":10.55' "$tmp/orb" && grep -q '"stable":true' "$tmp/orb" && grep -q '"sequence":\["stick","slip+"\]' "$tmp/orb" && ok || ko "orbit json"
grep -q '"multipliers":\[{"re":' "$tmp/orb" && ok || ko "orbit multipliers"
$S continue $G --param beta_v --from 0 --to 300 >"$tmp/br" 2>"$tmp/br.err"
head -1 "$tmp/br" | grep -q '^#beta_v	period	stick_duration	max_theta_dot	max_abs_multiplier	stable	label	x1	x2	x3$' && ok || ko "continue header"
tail -1 "$tmp/br" | cut -f7 | grep -qx grazing && ok || ko "branch ends in grazing"
grep -q 'branch ends at 130.25' "$tmp/br.err" && ok || ko "end reported"
$S continue $G --param beta_v --from 0 --to 300 --json 2>/dev/null | grep -q '"special":\[{"type":"grazing","param":130.25' && ok || ko "continue json"
$S continue $G --param Omega_0 --from 1 --to 20 --max-points 5 >/dev/null 2>"$tmp/mp.err"
grep -q 'max-points reached after 5 points' "$tmp/mp.err" && ! grep -q 'grazing is near' "$tmp/mp.err" && ok || ko "max-points reported"
# --max-points stops a branch just short of a tangent release (a random
# set's, which ends there named at 114 points): the note
$S continue -s J_T=993.96535075805832 -s J_B=73.155478558286902 \
    -s k=1940.0939496810292 -s W=145075.67568512494 \
    -s Omega_0=4.9396503084489121 -s kappa_p=11.447751883916803 \
    -s kappa_i=108.23636022442544 -s beta_v=0 -s C_f=0.016039319657872721 \
    -s S_f=0.064297571326632039 --rule static --param W --from 145075.67568512494 \
    --to 435227.0270553748 --max-points 100 >/dev/null 2>"$tmp/mp.err"
grep -q "stick's release is within .* of tangent .*grazing is near" "$tmp/mp.err" && ok || ko "near grazing noted"
expect_status 2 $S continue $G --param nosuch --from 0 --to 1
expect_status 2 $S continue $G --param beta_v --from 0
expect_status 2 $S continue $G --param beta_v --from -5 --to 10
expect_status 2 $S continue $G --param beta_v --from 0 --to 10 --branch equilibrium
expect_status 2 $S orbit --guess 1,2
expect_status 2 $S poincare --returns 0
expect_status 1 $S orbit -s J_T=500

# Smooth model behind the same contract.
$S simulate --model smooth --t-end 1 --dt-out 0.5 >"$tmp/sm" 2>/dev/null
head -1 "$tmp/sm" | grep -q '^#t	alpha	alpha_dot	theta	theta_dot	u	phase$' && ok || ko "smooth header"
[ "$(grep -vc '^#' "$tmp/sm")" = 3 ] && ok || ko "smooth rows"
$S simulate --model smooth --events --t-end 10 --stats >"$tmp/sev" 2>"$tmp/sst"
awk 'NR==2 && $2=="stick" && $3=="slip+" {f=1} END{exit !f}' "$tmp/sev" && ok || ko "smooth first event"
grep -q 'steps [0-9]*, rejected [0-9]*, rhs [0-9]*' "$tmp/sst" && ok || ko "smooth --stats"
$S simulate --model smooth --events --json --t-end 10 | grep -q '"stats":{"steps":' && ok || ko "smooth json stats"
for st in rk2 rk4 rkf45 rkck rk8pd rk1imp rk2imp rk4imp bsimp msadams msbdf; do
    $S simulate --model smooth --stepper $st --rtol 1e-6 --atol 1e-6 --events --t-end 6 >"$tmp/st" 2>/dev/null \
        && awk 'NR==2 && $3=="slip+" {f=1} END{exit !f}' "$tmp/st" && ok || ko "stepper $st"
done
# stiff smooth runs (issue 23): the default notices the stiffness, says so,
# and reports phase changes only; a stiff orbit ends with a named reason.
$S simulate --model smooth -s J_B=0.01 --t-end 10 --events --stats >"$tmp/stf" 2>"$tmp/stfe"
[ "$(grep -vc '^#' "$tmp/stf")" = 4 ] && ok || ko "stiff smooth: 4 events"
awk '!/^#/ && $2 == $3 {bad = 1} END{exit bad}' "$tmp/stf" && ok || ko "stiff smooth: no same-phase event"
grep -q 'stepper auto: [1-9][0-9]* of [0-9]* steps by bsimp' "$tmp/stfe" && ok || ko "stiff smooth: --stats names the switch"
$S simulate --model smooth -s J_B=0.01 --t-end 1 --events --json | grep -q '"to_implicit":[1-9]' && ok || ko "stiff smooth: json switch"
$S simulate --model smooth -s W=1e9 --events --t-end 10 >"$tmp/w9" 2>/dev/null && [ "$(grep -vc '^#' "$tmp/w9")" -le 4 ] && ok || ko "W=1e9: no chatter"
# orbit --model smooth at W = 1e9 and J_B = 1e-6: the collocation (the
# default) finds the cycle from the auto stepper's attractor and bsimp's
# period (tests/test_stiff.c checks it against msbdf): W = 1e9, a 96552.7 s
# cycle, stable; J_B = 1e-6, 2.649 s, multipliers 0.819 and 0.0231
$S orbit --model smooth -s W=1e9 >"$tmp/o9c" 2>"$tmp/o9" && awk -F'\t' '!/^#/ {ok = $1 > 96552.6 && $1 < 96552.8 && $4 == 1} END{exit !ok}' "$tmp/o9c" && ok || ko "W=1e9 orbit: the cycle by collocation: $(cat "$tmp/o9c" "$tmp/o9")"
$S orbit --model smooth -s J_B=1e-6 >"$tmp/o9c" 2>"$tmp/o9" && awk -F'\t' '!/^#/ {ok = $1 > 2.649 && $1 < 2.6492 && $4 == 1 && $9 > 0.818 && $9 < 0.820} END{exit !ok}' "$tmp/o9c" && ok || ko "J_B=1e-6 orbit: the cycle by collocation: $(cat "$tmp/o9c" "$tmp/o9")"
# shooting on the section map (rk8pd) still stops on its budget, with a
# named reason and what the attractor is, by the simulation's auto
# stepper: a slip-stick cycle of 96552.7 s (slip 74.4 s); J_B = 1e-6:
# 2.66 s, slips of 1.8e-4 s (issue 23.3)
$S orbit --model smooth --method shooting -s W=1e9 >/dev/null 2>"$tmp/o9"; [ $? = 1 ] && grep -q SS_EMAXITER "$tmp/o9" && ok || ko "W=1e9 orbit --method shooting: a named reason"
grep -q 'note: simulated with the default stepper (auto) .* slip-stick: its last stick onsets 96552.7 s apart .* a cycle' "$tmp/o9" && ok || ko "W=1e9 orbit: the attractor named: $(cat "$tmp/o9")"
$S orbit --model smooth --method shooting -s J_B=1e-6 >/dev/null 2>"$tmp/o9"; [ $? = 1 ] && grep -q 'SS_EMAXITER.*stiff' "$tmp/o9" && grep -q 'the motion is slip-stick: its last stick onsets 2.66[0-9]* s apart' "$tmp/o9" && ok || ko "J_B=1e-6 orbit --method shooting: a named reason and the attractor: $(cat "$tmp/o9")"
# beyond what the stiff start reaches: a named reason, in bounded time
$S orbit --model smooth -s W=1e10 >/dev/null 2>"$tmp/o9"; [ $? = 1 ] && grep -q 'SS_EMAXITER' "$tmp/o9" && ok || ko "W=1e10 orbit: a named reason: $(cat "$tmp/o9")"
expect_status 2 $S simulate --model smooth --stepper euler
expect_message euler $S simulate --model smooth --stepper euler
expect_status 2 $S simulate --model smooth --rtol 0
expect_status 2 $S simulate --model smooth --eps-stick -1
expect_status 2 $S simulate --stats

# compare: both models from one initial state.
$S compare --t-end 20 >"$tmp/cmp" 2>/dev/null
head -1 "$tmp/cmp" | grep -q '^#model	sticks	stick_total	first_release	final_phase	max_delta_theta_dot	max_delta_alpha_dot$' && ok || ko "compare header"
[ "$(grep -vc '^#' "$tmp/cmp")" = 2 ] && ok || ko "compare rows"
$S compare --t-end 20 --json | grep -q '"max_delta_theta_dot":' && ok || ko "compare json"
expect_status 2 $S compare --model smooth
expect_status 2 $S compare --t-end -3

# curve: the piecewise grazing curve in (Omega_0, W) is a ray (the model is
# invariant under (Omega_0, W, x) -> c (Omega_0, W, x)).
$S curve grazing --x Omega_0:2:20 --y W:1e4:4e4 -s kappa_p=50 -s kappa_i=750 -s W=2e4 --max-points 20 >"$tmp/cv" 2>/dev/null
head -1 "$tmp/cv" | grep -q '^#Omega_0	W	period	residual	branch	x1	x2	x3$' && ok || ko "curve header"
awk '!/^#/ {r = $1 / $2; if (n++ == 0) r0 = r; if ((r / r0 - 1) ^ 2 > 1e-18) bad = 1} END{exit bad || n < 30}' "$tmp/cv" && ok || ko "curve ray"
$S curve hopf --model smooth --x Omega_0:2:40 --y W:1e4:3e4 -s kappa_p=50 -s kappa_i=750 -s W=2e4 --max-points 2 --json 2>/dev/null | grep -q '"stop":\["SS_HORIZON","SS_HORIZON"\]' && ok || ko "curve json"
expect_status 2 $S curve hopf --x Omega_0:2:40 --y W:1e4:3e4
expect_status 2 $S curve cusp --x Omega_0:2:40 --y W:1e4:3e4
expect_status 2 $S curve fold --x Omega_0:2:40 --y Omega_0:1:3
expect_status 2 $S curve fold --x Omega_0:4:2 --y W:1:3
expect_status 2 $S curve fold --x Nope:1:2 --y W:1:3
expect_status 2 $S curve fold --y W:1:3

# continue --switch period-doubling (issue 24.3): the branch to its first
# period doubling (J_B = 82.652, period 7.643), then the doubled cycle:
# twice the period, two returns, the JSON's "switch" at its first point.
$S continue -s kappa_p=50 -s kappa_i=750 --param J_B --from 446 --to 1 --switch period-doubling >"$tmp/sw" 2>"$tmp/sw.err"
awk -F'\t' '!/^#/ { if (pd) { if ($2 < 1.99 * p || $2 > 2.01 * p) bad = 1; n++ }
    if ($7 == "period-doubling" && !pd) { pd = 1; p = $2; if ($1 < 82.651 || $1 > 82.653 || p < 7.642 || p > 7.644) bad = 1 } }
    END { exit bad || n < 5 }' "$tmp/sw" && ok || ko "continue --switch: the doubled cycle's period after the period doubling"
grep -q 'doubled cycle (two returns' "$tmp/sw.err" && ok || ko "continue --switch: stderr names the switch"
$S continue -s kappa_p=50 -s kappa_i=750 --param J_B --from 446 --to 1 --switch period-doubling --json 2>/dev/null >"$tmp/sw.json"
if ! command -v python3 >/dev/null 2>&1; then
    grep -q '"switch":{"type":"period-doubling"' "$tmp/sw.json" && ok || ko "continue --switch --json: the switch marked"
else python3 - "$tmp/sw.json" <<'PY' && ok || ko "continue --switch --json: the switch marked"
import json, sys
d = json.load(open(sys.argv[1]))
s = d["switch"]; i = s["first_point"]
assert s["type"] == "period-doubling" and s["returns"] == 2
assert d["points"][i - 1]["label"] == "period-doubling"
assert abs(d["points"][i]["period"] - 2 * d["points"][i - 1]["period"]) < 1e-3
assert d["points"][i]["sequence"] == ["stick", "slip+", "stick", "slip+"]
assert abs(s["multiplier"] + 1) < 1e-6
PY
fi
expect_status 2 $S continue --param J_B --from 446 --to 1 --switch hopf
expect_message 'period-doubling' $S continue --param J_B --from 446 --to 1 --switch hopf
expect_status 2 $S continue --param J_B --from 446 --to 1 --switch period-doubling --resume "$tmp/sw"
$S continue -s kappa_p=50 -s kappa_i=750 --param beta_v --from 0 --to 10 --max-points 3 --switch period-doubling >/dev/null 2>"$tmp/sw.err"
grep -q 'no period doubling' "$tmp/sw.err" && ok || ko "continue --switch: says when there is none"

# The smooth model's section map switches too: kappa_p = 50, kappa_i =
# 750, C_f = 0.02, k from 1940: period doubling at k = 1959.27; the
# doubled cycle's last point, simulated by the smooth integrator from its
# section state (theta_dot = Omega_0 there), has stick onsets whose gaps
# alternate between two values that add up to its period.
$S continue --model smooth --method shooting -s kappa_p=50 -s kappa_i=750 -s C_f=0.02 --param k --from 1940 --to 2000 --switch period-doubling --max-points 60 >"$tmp/smsw" 2>"$tmp/smsw.err"
grep -q 'period doubling at k = 1959\.26' "$tmp/smsw.err" && ok || ko "smooth --switch: the period doubling at k = 1959.27"
L=$(tail -1 "$tmp/smsw")
set -- $L
k=$1 T=$2
ad=$(awk -v a="$9" 'BEGIN { printf "%.17g", a + 13.09 }')
$S simulate --model smooth -s kappa_p=50 -s kappa_i=750 -s C_f=0.02 -s k="$k" --ic "$8,$ad,${10},13.09" \
    --t-end "$(awk -v t="$T" 'BEGIN { print 3.2 * t }')" --events --rtol 1e-11 --atol 1e-11 >"$tmp/smsim" 2>/dev/null
awk -F'\t' -v T="$T" '$2 == "slip+" && $3 == "stick" { if (n++) g[n - 1] = $1 - p; p = $1 }
    function abs(x) { return x < 0 ? -x : x }
    END { if (n < 6) exit 1
          if (abs(g[2] + g[3] - T) > 1e-6 * T || abs(g[4] + g[5] - T) > 1e-6 * T) exit 1
          if (abs(g[2] - g[4]) > 1e-6 * T || abs(g[2] - g[3]) < 1e-3 * T) exit 1 }' "$tmp/smsim" \
    && ok || ko "smooth --switch: the doubled cycle against the smooth simulation (period $T)"

# Issue 22.6: a continuation whose start fails (at beta_v = 250 the smooth
# model settles into the steady rotation: no cycle to start from) exits 1
# with that reason, in TSV and in JSON (no points, the stop named); it had
# printed the reason and exited 0.
$S continue --model smooth -s kappa_p=50 -s kappa_i=750 --param beta_v --from 250 --to 270 >"$tmp/fs" 2>"$tmp/fs.err"
st=$?
[ "$st" = 1 ] && grep -q 'SS_NEVER: at beta_v = 250 the motion settles into the steady rotation' "$tmp/fs.err" &&
    [ "$(grep -vc '^#' "$tmp/fs")" = 0 ] && ok || ko "failed smooth start: exit $st: $(cat "$tmp/fs.err")"
$S continue --model smooth -s kappa_p=50 -s kappa_i=750 --param beta_v --from 250 --to 270 --json >"$tmp/fs.json" 2>/dev/null
st=$?
[ "$st" = 1 ] && python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(not (d["points"] == [] and d["stop"]["status"] == "SS_NEVER"))' "$tmp/fs.json" &&
    ok || ko "failed smooth start --json: exit $st: $(cat "$tmp/fs.json")"

# Issue 22.8: the steady rotation's branch names its stability column for
# what it holds, the largest real part of the eigenvalues (the Hopf row's
# is 0 to rounding), and its hopf row's max_theta_dot is Omega_0 (13.09).
$S continue --model smooth -s kappa_p=50 -s kappa_i=750 --branch equilibrium --param beta_v --from 0 --to 100 --max-points 20 >"$tmp/eq" 2>/dev/null
awk -F'\t' 'NR == 1 { ok = $5 == "max_real_eigenvalue"; next }
    $7 == "hopf" { h++; if ($4 != 13.09 || ($5 < 0 ? -$5 : $5) > 1e-9) ok = 0 }
    END { exit !(ok && h == 1) }' "$tmp/eq" && ok || ko "equilibrium branch: column 5 named max_real_eigenvalue, hopf row at Omega_0: $(head -1 "$tmp/eq")"
$S continue --model smooth -s kappa_p=50 -s kappa_i=750 --branch equilibrium --param beta_v --from 0 --to 100 --max-points 5 --json >"$tmp/eq.json" 2>/dev/null
python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["points"][0]; sys.exit(not ("max_real_eigenvalue" in p and "eigenvalues" in p and "multipliers" not in p and "max_abs_multiplier" not in p))' "$tmp/eq.json" &&
    ok || ko "equilibrium branch --json: eigenvalues named as such"

# Issue 22: the smooth model's Omega_0 branch from the attractor at 10
# rises to the fold at 93.93, falls on its unstable side and ends where
# the cycle shrinks onto the steady rotation (the Hopf point 23.0621); it
# passed through that point onto its mirror (the same cycles half a period
# on), labelled the passage a fold at 23.33 and retraced the branch.  Here:
# one fold, the parameter monotone on each side of it, the end named and
# labelled hopf, the cycle there small, the fold and the Hopf point where
# the branch from the Hopf point (--start hopf) has them.
$S continue --model smooth --param Omega_0 --from 10 --to 100 -s kappa_p=50 -s kappa_i=750 >"$tmp/om" 2>"$tmp/om.err"
$S continue --model smooth --start hopf --param Omega_0 --from 20 --to 100 -s kappa_p=50 -s kappa_i=750 >"$tmp/omh" 2>/dev/null
grep -q 'the branch ends at a Hopf point at 23\.0621' "$tmp/om.err" && ok || ko "Omega_0 from 10: the end named: $(cat "$tmp/om.err")"
hf=$(awk -F'\t' '$7 == "fold" {print $1; exit}' "$tmp/omh")
hh=$(awk -F'\t' '$7 == "hopf" {print $1; exit}' "$tmp/omh")
awk -F'\t' -v hf="$hf" -v hh="$hh" '
    function abs(x) { return x < 0 ? -x : x }
    /^#/ { next }
    { n++ }
    $7 == "fold" { nf++; f = $1; side = 1; p = f; if (abs(f - hf) > 1e-8 * hf) bad = bad "; " "fold " f " vs " hf ; next }
    $7 == "hopf" { nh++; if (abs($1 - hh) > 1e-8 * hh) bad = bad "; " "hopf " $1 " vs " hh ; if (n != NR - 1) bad = bad "; " "hopf not last" ; next }
    $7 != "-" { bad = bad "; " "label " $7 }
    { a = $4 - $1; if (a > amax) amax = a; last = a
      if (n > 1 && !side && $1 <= p) bad = bad "; " "Omega_0 falls before the fold at " $1
      if (n > 1 && side && $1 >= p) bad = bad "; Omega_0 rises after the fold at " $1
      p = $1 }
    END { if (nf != 1) bad = bad "; " nf " folds"; if (nh != 1) bad = bad "; " nh " hopf rows"
          if (last > 0.1 * amax) bad = bad "; the last cycle not small: " last
          if (bad) { print bad; exit 1 } }' "$tmp/om" >"$tmp/om.why" \
    && ok || ko "Omega_0 from 10: the true branch (fold 93.93, Hopf 23.0621): $(cat "$tmp/om.why")"

# step settings (AUTO's DS, DSMIN, DSMAX): a larger first and largest step
# reach further in as many points; bad ones refused by name.
$S continue -s kappa_p=50 -s kappa_i=750 --param J_B --from 446 --to 1 --max-points 4 --step 0.01 --step-max 0.01 >"$tmp/st1" 2>/dev/null
$S continue -s kappa_p=50 -s kappa_i=750 --param J_B --from 446 --to 1 --max-points 4 --step 0.2 --step-max 0.2 >"$tmp/st2" 2>/dev/null
a=$(tail -1 "$tmp/st1" | cut -f1) b=$(tail -1 "$tmp/st2" | cut -f1)
awk -v a="$a" -v b="$b" 'BEGIN { exit !(a < 446 && b < a - 10) }' && ok || ko "continue --step: 0.2 goes further than 0.01 ($a, $b)"
expect_status 2 $S continue --param J_B --from 446 --to 1 --step 0
expect_message -- '--step-min' $S continue --param J_B --from 446 --to 1 --step-min 1 --step-max 0.1
expect_message -- '--step ' $S continue --param J_B --from 446 --to 1 --step 2
expect_status 2 $S continue --param J_B --from 446 --to 1 --step-max x

# A UTF-8 byte-order mark at the head of a --params file is accepted
# (issue 24.11); -s and --params apply in the order given, the last wins.
printf '\357\273\277k = 900\n' >"$tmp/bom.par"
$S eig --params "$tmp/bom.par" >"$tmp/bom1" 2>"$tmp/bom.err" && $S eig -s k=900 >"$tmp/bom2" && cmp -s "$tmp/bom1" "$tmp/bom2" && ok || ko "--params with a byte-order mark: $(cat "$tmp/bom.err")"
printf 'k = 900\n' >"$tmp/k900.par"
$S eig -s k=800 --params "$tmp/k900.par" >"$tmp/ord1" && $S eig --params "$tmp/k900.par" -s k=800 >"$tmp/ord2" && $S eig -s k=800 >"$tmp/ord3" \
    && cmp -s "$tmp/ord1" "$tmp/bom2" && cmp -s "$tmp/ord2" "$tmp/ord3" && ok || ko "-s and --params: the last given wins"

# map: rows of class other carry the reason in the sequence column.
$S map --x Omega_0:0.5:20:3 --y W:2e4:2e5:2 -s kappa_p=50 -s kappa_i=750 --t-end 5 >"$tmp/mo" 2>/dev/null
awk -F'\t' '!/^#/ { n++; if ($3 != "other" || $NF !~ /^SS_HORIZON: neither a cycle nor the steady rotation reached within the horizon/) bad = 1 } END { exit bad || n != 6 }' "$tmp/mo" && ok || ko "map: other rows name their reason"
$S map --help | grep -q '%%' && ko "map --help: a stray %%" || ok

# continue in kappa_i reaches 0 (issue 23.5): the last row at kappa_i = 0
# exactly; its x1 is -(the held integral torque) / kappa_i,start, and the
# kappa_i = 0 orbit at Omega_0' = Omega_0 + torque / kappa_p has its period
$S continue --param kappa_i --from 750 --to 0 -s kappa_p=3000 >"$tmp/ki0" 2>/dev/null
last=$(tail -1 "$tmp/ki0")
w0=$(echo "$last" | awk -F'\t' '$1 == 0 { printf "%.17g", 13.09 - 750 * $8 / 3000 }')
if [ -n "$w0" ]; then
    T=$($S orbit -s kappa_i=0 -s kappa_p=3000 -s Omega_0="$w0" | awk -F'\t' '!/^#/ { print $1 }')
    echo "$last" | awk -F'\t' -v T="$T" '{ d = ($2 - T) / T; exit !(d * d < 1e-24) }' && ok || ko "kappa_i -> 0: the end's period $(echo "$last" | cut -f2) vs the orbit at Omega_0' $w0: $T"
else
    ko "continue kappa_i 750 -> 0 (kappa_p = 3000) does not end at 0: $last"
fi

# the smooth model's branch (collocation) lands on kappa_i = 0 too, its
# held torque's multiplier 1 of kind drift, not an instability (the cycle
# there against rk8pd: tests/test_smooth_ki.c)
$S continue --model smooth --param kappa_i --from 750 --to 0 -s kappa_p=3000 --json >"$tmp/ki0s" 2>/dev/null
if ! command -v python3 >/dev/null 2>&1; then
    grep -q '"trivial_kind":"drift"' "$tmp/ki0s" && ok || ko "smooth continue kappa_i 750 -> 0: no drift multiplier"
else python3 - "$tmp/ki0s" <<'PY' && ok || ko "smooth continue kappa_i 750 -> 0: no stable end at 0 with a drift multiplier"
import json, sys
p = json.load(open(sys.argv[1]))["points"][-1]
kinds = [m.get("trivial_kind") for m in p["multipliers"]]
sys.exit(not (p["param"] == 0 and p["stable"] and kinds.count("drift") == 1))
PY
fi

# Every command that can run long prints a progress line on stderr once it
# has run a second, and stops on SIGINT with status 130 and a named reason
# (issue 23.3).  Each case runs for many seconds uninterrupted (measured on
# the loaded 2-core machine: simulate 1e9 s for hours, poincare 1e7 returns
# about 30 s, orbit --skip 1e8 about 40 s, the W branch to 1e12 with 1e6
# points minutes, the kappa_i grazing curve over a minute, compare and the
# 600 x 600 map some 20 s, the smooth orbit by collocation at W = 1e11 9 s,
# its stiff attractor search, whose events' re-integrations take seconds,
# and the collocation's branch from it);
# SIGINT comes at 1.6 s.
long_run() {
    pat=$1; shift
    "$@" >/dev/null 2>"$tmp/lr.err" &
    pid=$!
    sleep 1.6
    if ! kill -0 $pid 2>/dev/null; then
        wait $pid; ko "long run ended before 1.6 s (status $?): $*"; return
    fi
    grep -q -- "$pat" "$tmp/lr.err" || { ko "no progress line '$pat' after 1.6 s: $*"; cat "$tmp/lr.err"; }
    kill -INT $pid
    wait $pid; st=$?
    [ "$st" = 130 ] && grep -q 'SS_EINTERRUPT\|interrupted' "$tmp/lr.err" && ok || { ko "SIGINT: status $st, not 130 with a named reason: $*"; tail -2 "$tmp/lr.err"; }
}
GL="-s J_T=500 -s kappa_p=50 -s kappa_i=750"
long_run 'simulate: t = .* phases' $S simulate $GL --t-end 1e9 --events
long_run 'simulate: t = .* steps' $S simulate --model smooth $GL --t-end 1e9 --events
long_run 'poincare: .* returns, at t = ' $S poincare $GL --returns 1e7
long_run 'poincare: .* returns, at t = ' $S poincare --model smooth $GL --returns 1e7
long_run 'orbit: transient at t = .* stick onsets' $S orbit $GL --skip 100000000
long_run 'orbit: flow at t = .* steps' $S orbit --model smooth -s W=1e11
long_run 'continue: flow at t = .* steps' $S continue --model smooth -s W=1e11 --param W --from 1e11 --to 2e11
long_run 'continue: .* points, at ' $S continue $GL --param W --from 1e5 --to 1e12 --max-points 1000000
long_run 'continue: .* points, at ' $S continue --model smooth $GL --param W --from 2e4 --to 1e7
long_run 'curve: .* points, at beta_v = ' $S curve grazing --x beta_v:0:300 --y kappa_i:1:1e9 $GL --max-points 1000000
long_run 'compare: smooth run at t = ' $S compare $GL --t-end 1e5
long_run 'map: .* of 360000 points' $S map --x Omega_0:2:20:600 --y W:2e4:2e5:600 $GL
# The smooth model's stiff cycle search is bounded (1e6 steps a flow):
# about 1.4 s at J_B = 1; where it runs past 1.2 s its progress line is
# there, and SIGINT at 0.3 s stops it with 130.
t0=$(date +%s.%N)
$S orbit --model smooth --method shooting -s J_B=1 >/dev/null 2>"$tmp/so.err"
t1=$(date +%s.%N)
if awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a > 1.2) }'; then
    grep -q 'orbit: flow at t = .* steps' "$tmp/so.err" && ok || ko "smooth orbit: no progress line in a run over 1.2 s"
fi
$S orbit --model smooth --method shooting -s J_B=1 >/dev/null 2>"$tmp/so.err" &
pid=$!
sleep 0.3
kill -INT $pid; wait $pid; st=$?
[ "$st" = 130 ] && grep -q SS_EINTERRUPT "$tmp/so.err" && ok || ko "smooth orbit SIGINT: status $st"

# --resume of the smooth model's branch by collocation (the default
# method): interrupted (STICKSLIP_TEST_STOP_AT stops the run at a known
# row, then SIGINT) before and after its fold and resumed, the table is the
# uninterrupted run's: its rows kept, the branch going on the same way
# (after the fold, down in beta_v, no second fold), no row twice, the
# fold (AUTO-07p: 258.94104951) within 1e-8 and the last row (the landing
# on beta_v = 100) within 1e-9 of the uninterrupted run's, as many rows
# give or take 3 (the resumed steps start from the last one, not from the
# driver's own step).  A table of other parameters is refused (status 2)
# and left as it was.
SMR="continue --model smooth -s kappa_p=50 -s kappa_i=750 --param beta_v --from 100 --to 400"
$S $SMR >"$tmp/smr.ref" 2>/dev/null
nref=$(grep -vc '^#' "$tmp/smr.ref")
# (SIGKILL at row 40, stdout to the file, and its last row torn, 40
# bytes of the next one: the resume drops the torn part)
for run in "INT 20 130" "INT 60 130" "KILL 40 137"; do
    set -- $run
    sig=$1 k=$2 want=$3
    f=$tmp/smr.$k
    STICKSLIP_TEST_STOP_AT=$k $S $SMR >"$f" 2>/dev/null &
    pid=$!
    i=0
    while [ $i -lt 3000 ]; do
        case $(ps -o stat= -p $pid 2>/dev/null) in T*|t*|Z*|'') break ;; esac
        sleep 0.01; i=$((i + 1))
    done
    kill -s $sig $pid 2>/dev/null; kill -CONT $pid 2>/dev/null
    wait $pid 2>/dev/null; st=$?
    nk=$(($(wc -l <"$f") - 1))
    [ "$sig" = KILL ] && sed -n "$((nk + 2))p" "$tmp/smr.ref" | cut -c1-40 | tr -d '\n' >>"$f"
    cp "$f" "$f.kept"
    $S $SMR --resume "$f" 2>"$f.err"; st2=$?
    if [ "$st" != "$want" ] || [ "$nk" -lt "$k" ] || [ "$nk" -ge "$nref" ]; then
        ko "smooth --resume after SIG$sig at row $k: the interrupted run (status $st, $nk rows)"
    elif [ "$st2" != 0 ]; then
        ko "smooth --resume after SIG$sig at row $k: status $st2: $(cat "$f.err")"
    elif head -n "$((nk + 1))" "$f.kept" >"$f.k1" &&
         ! head -n "$((nk + 1))" "$f" | cmp -s - "$f.k1"; then
        ko "smooth --resume after SIG$sig at row $k: the kept rows changed"
    else
        awk -F'\t' -v nk="$nk" -v nref="$nref" '
            FNR == 1 { file++; next }
            file == 1 { if ($7 == "fold") rf = $1; rl = $1; rT = $2; next }
            $7 == "fold" { nf++; gf = $1 }
            { n++; if (n > 1 && $1 == pp && $2 == pT) dup = n
              if (n == nk + 1) { step = $1 - pp; back = ppp - pp }
              ppp = pp; pp = $1; pT = $2 }
            END {
                rel = (gf - rf) / rf; if (rel < 0) rel = -rel
                el = (pT - rT) / rT; if (el < 0) el = -el
                d = n - nref; if (d < 0) d = -d
                # past the fold the branch goes down in beta_v: so does
                # the first resumed step, as the last kept one did
                if (nf != 1) { print "folds " nf; exit 1 }
                if (rel > 1e-8) { print "fold off by " rel; exit 1 }
                if (pp != rl || el > 1e-9) { print "end " pp " " pT; exit 1 }
                if (dup) { print "row " dup " twice"; exit 1 }
                if (d > 3) { print n " rows, uninterrupted " nref; exit 1 }
                if (step * back >= 0) { print "turned back: step " step; exit 1 }
            }' "$tmp/smr.ref" "$f" >"$f.why" && ok ||
            ko "smooth --resume after SIG$sig at row $k: $(cat "$f.why")"
    fi
done
# the uninterrupted table resumed: it ends on beta_v = 100, left as it is
cp "$tmp/smr.ref" "$tmp/smr.done"
$S $SMR --resume "$tmp/smr.done" 2>/dev/null && cmp -s "$tmp/smr.ref" "$tmp/smr.done" && ok || ko "smooth --resume of a finished table changed it"
head -n 31 "$tmp/smr.ref" >"$tmp/smr.bad"
cp "$tmp/smr.bad" "$tmp/smr.bad0"
expect_status 2 $S $SMR -s k=400 --resume "$tmp/smr.bad"
cmp -s "$tmp/smr.bad" "$tmp/smr.bad0" && ok || ko "smooth --resume refused: the file was changed"
expect_message 'is not a cycle of these parameters' $S $SMR -s k=400 --resume "$tmp/smr.bad"
expect_status 2 $S continue --model smooth -s kappa_p=50 -s kappa_i=750 --branch equilibrium --param beta_v --from 0 --to 100 --resume "$tmp/smr.bad"

echo "cli: $pass passed, $fail failed"
[ "$fail" = 0 ]
