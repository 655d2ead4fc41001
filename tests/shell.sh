#!/bin/sh
# tests/shell.sh: `stickslip shell` through a pipe and through a
# pseudo-terminal (tests/shell/pty_drive.py, python3's pty module).
# usage: sh tests/shell.sh [build/stickslip]; prints "shell: N passed, M
# failed" and exits non-zero on failure.
S=${1:-build/stickslip}
case $S in /*) ;; *) S=$PWD/$S ;; esac
here=$(cd "$(dirname "$0")" && pwd)
if [ ! -x "$S" ]; then
    echo "shell: no program $S"
    echo "shell: 0 passed, 1 failed"
    exit 1
fi
pass=0 fail=0
tmp=$(mktemp -d)
trap '[ -n "$KEEP" ] || rm -rf "$tmp"' EXIT
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }
tab=$(printf '\t')
# No window, no user configuration, no user history.
unset DISPLAY
INPUTRC=/dev/null TERM=dumb STICKSLIP_HISTORY=$tmp/history
export INPUTRC TERM STICKSLIP_HISTORY

# sh_run NAME [OPTIONS]: run the shell on $tmp/NAME.in, stdout to
# $tmp/NAME.out, stderr to $tmp/NAME.err, status in $rc.
sh_run() {
    name=$1; shift
    "$S" shell "$@" <"$tmp/$name.in" >"$tmp/$name.out" 2>"$tmp/$name.err"
    rc=$?
}

# ---- through a pipe -----------------------------------------------------

# Tables on stdout, no prompt, nothing on stderr.
printf 'show kappa_p\n# a comment\n\n  show   "J_B"  # trailing\n' >"$tmp/a.in"
sh_run a
[ "$rc" = 0 ] && ok || ko "pipe: status $rc"
printf '#name\tvalue\nkappa_p\t750\n#name\tvalue\nJ_B\t446\n' >"$tmp/a.want"
cmp -s "$tmp/a.out" "$tmp/a.want" && ok || ko "pipe: show table"
[ -s "$tmp/a.err" ] && ko "pipe: stderr not empty" || ok
grep -q 'stickslip>' "$tmp/a.out" && ko "pipe: prompt printed" || ok

# set / show, NAME=VALUE, settings, ic forms, model and rule words.
cat >"$tmp/b.in" <<'EOF'
set kappa_p 50
set kappa_i=750
set max_points 7
ic 1, 2, 3, 4
rule static
model smooth
show kappa_p kappa_i max_points ic rule model
ic 0.5,0,0,0
model piecewise
show ic model
EOF
sh_run b
printf '#name\tvalue\nkappa_p\t50\nkappa_i\t750\nmax_points\t7\nic\t1,2,3,4\nrule\tstatic\nmodel\tsmooth\n#name\tvalue\nic\t0.5,0,0,0\nmodel\tpiecewise\n' >"$tmp/b.want"
[ "$rc" = 0 ] && cmp -s "$tmp/b.out" "$tmp/b.want" && ok || ko "set/show/ic/rule/model"

# A failing command stops a script with status 1; the message names the
# line, the command and what went wrong.
printf 'show k\nset nosuch 1\nshow kappa_p\n' >"$tmp/c.in"
sh_run c
[ "$rc" = 1 ] && ok || ko "failing command: status $rc != 1"
[ "$(grep -c . "$tmp/c.out")" = 2 ] && ok || ko "failing command: stops there"
grep -q '<stdin>:2: set: .*nosuch' "$tmp/c.err" && ok || ko "failing command: message"
# --keep-going runs everything and still exits 1.
sh_run c --keep-going
[ "$rc" = 1 ] && ok || ko "--keep-going: status $rc != 1"
grep -q "^kappa_p${tab}750$" "$tmp/c.out" && ok || ko "--keep-going: later commands run"
printf 'show k\nshow W\n' >"$tmp/c2.in"
sh_run c2 --keep-going
[ "$rc" = 0 ] && ok || ko "--keep-going, all good: status $rc"

# Bad values and unknown words carry the library's status name and
# message; the session goes on (--keep-going) unchanged.
cat >"$tmp/d.in" <<'EOF'
frobnicate
set kappa_p abc
set J_B -5
ic 1,2,3
model magic
continue nosuch 0 1
from 99
plot nothing to x.pdf
show kappa_p J_B
EOF
sh_run d --keep-going
[ "$rc" = 1 ] && ok || ko "bad input: status $rc"
grep -q "unknown command 'frobnicate'" "$tmp/d.err" && ok || ko "unknown command message"
grep -q "set: SS_EINVAL: parameter kappa_p = 'abc' is not a number" "$tmp/d.err" && ok || ko "bad number message"
grep -q "set: SS_EINVAL: parameter J_B = -5 must be positive" "$tmp/d.err" && ok || ko "bad value message"
[ "$(grep -c 'stickslip shell: <stdin>:' "$tmp/d.err")" -ge 8 ] && ok || ko "one message per bad command"
printf '#name\tvalue\nkappa_p\t750\nJ_B\t446\n' >"$tmp/d.want"
cmp -s "$tmp/d.out" "$tmp/d.want" && ok || ko "bad input leaves the state"
# A computation that fails (no cycle: Newton / no stick onset) keeps the
# session and says why, with the status name.
printf 'set J_T 500\norbit\nshow J_T\n' >"$tmp/e.in"
sh_run e --keep-going
[ "$rc" = 1 ] && ok || ko "failing orbit: status $rc"
grep -q 'orbit: SS_[A-Z]*: ' "$tmp/e.err" && ok || ko "failing orbit: status name"
grep -q "^J_T${tab}500$" "$tmp/e.out" && ok || ko "failing orbit: session kept"
# S_f > C_f is checked when a computation starts.
printf 'set S_f 0.01\neig\n' >"$tmp/e2.in"
sh_run e2
[ "$rc" = 1 ] && grep -q 'eig: SS_EINVAL: static friction S_f' "$tmp/e2.err" && ok || ko "S_f <= C_f refused at eig"

# The beta_v continuation: the same special points as stickslip continue
# --json, to every printed digit (type, parameter value, period).
G="-s J_T=500 -s kappa_p=50 -s kappa_i=750"
# shellcheck disable=SC2086
"$S" continue $G --param beta_v --from 0 --to 300 --json 2>/dev/null \
    | grep -o '"special":\[.*\],"stop"' \
    | grep -o '"type":"[a-z-]*","param":[^,]*,"period":[^,]*' \
    | sed 's/"type":"\([a-z-]*\)","param":\([^,]*\),"period":\(.*\)/\1 \2 \3/' \
    >"$tmp/f.want"
cat >"$tmp/f.in" <<'EOF'
set J_T 500
set kappa_p 50
set kappa_i 750
continue beta_v 0 300
special
EOF
sh_run f
[ "$rc" = 0 ] && ok || ko "beta_v continuation: status $rc"
awk -F'\t' '/^#label/ {n++; next}
    n == 2 && $4 != "start" && $4 != "end" {print $4, $6, $7}' \
    "$tmp/f.out" >"$tmp/f.got"
[ -s "$tmp/f.want" ] && ok || ko "beta_v: the CLI gives special points"
cmp -s "$tmp/f.got" "$tmp/f.want" && ok || { ko "beta_v special points differ from the CLI"; diff "$tmp/f.got" "$tmp/f.want"; }
grep -q '^grazing 130\.25' "$tmp/f.got" && ok || ko "beta_v: grazing at 130.25"
# The end is bisected to 1e-9 relative (src/continuation.c), 1.3e-7 here:
# its digits beyond 130.257683 follow the event times' last bits.
grep -q "branch 1: 49 points, beta_v from 0 to 130\.257683[0-9]*; SS_NEVER" "$tmp/f.err" && ok || ko "beta_v: branch end reported"
# Labels 1, 2, ... with start and end; branches lists points and ends.
awk -F'\t' '$1 ~ /^[0-9]+$/ {print $1, $4}' "$tmp/f.out" | tail -2 >"$tmp/f.lab"
printf '1 start\n2 grazing\n' | cmp -s - "$tmp/f.lab" && ok || ko "labels 1 start, 2 grazing"
printf 'branches\nbranches 1\n' >>"$tmp/f.in"
sh_run f
grep -q "^1${tab}beta_v${tab}49${tab}1${tab}0${tab}130\.257683[0-9]*${tab}grazing${tab}SS_NEVER${tab}continue$" "$tmp/f.out" && ok || ko "branches row"
# (the columns the two have in common: param ... label)
"$S" continue $G --param beta_v --from 0 --to 300 2>/dev/null | cut -f1-7 >"$tmp/f.cli"
sed -n '/^#beta_v/,$p' "$tmp/f.out" | cut -f1-7 | cmp -s - "$tmp/f.cli" && ok || ko "branches 1 equals stickslip continue's table"

# curve LABEL: the grazing end followed in (beta_v, kappa_p), as stickslip
# curve follows it; a start label is refused.
sed '/^branches/d' "$tmp/f.in" >"$tmp/c.in"
printf 'curve 2 kappa_p 40 60 3\ncurve 1 kappa_p 40 60\n' >>"$tmp/c.in"
sh_run c
[ "$rc" = 1 ] && ok || ko "curve: status $rc"
grep -q "^#beta_v${tab}kappa_p${tab}period${tab}residual${tab}branch${tab}x1${tab}x2${tab}x3$" "$tmp/c.out" && ok || ko "curve header"
awk -F'\t' '$5 == 0 && $2 == 50 && $1 > 130.2576830 && $1 < 130.2576832 {f = 1} END {exit !f}' "$tmp/c.out" && ok || ko "curve: the start at kappa_p = 50 is the grazing end"
[ "$(awk -F'\t' '$5 == -1 || $5 == 1' "$tmp/c.out" | wc -l)" = 6 ] && ok || ko "curve: 3 points each way"
grep -q 'curve: label 1 is a start point' "$tmp/c.err" && ok || ko "curve: start label refused"

printf 'set J_T 500\nset kappa_p 50\nset kappa_i 750\ncontinue beta_v 0 300\ncurve 2 kappa_p 100 200\n' >"$tmp/c3.in"
sh_run c3
[ "$rc" = 1 ] && grep -q 'label 2 lies at kappa_p = 50, outside \[100, 200\]' "$tmp/c3.err" && ok || ko "curve: a start outside the box refused"
# from LABEL: back from the grazing end (opposite direction), and in
# another parameter; orbit at a label.
cat >"$tmp/g.in" <<'EOF'
set J_T 500
set kappa_p 50
set kappa_i 750
continue beta_v 0 300
from 2 beta_v 100
from 1 kappa_p 100
orbit 2
branches
EOF
sh_run g
[ "$rc" = 0 ] && ok || { ko "from: status $rc"; cat "$tmp/g.err"; }
grep -q "^2${tab}beta_v${tab}[0-9]*${tab}0${tab}130\.257683[0-9]*${tab}1[0-9][0-9][.0-9]*${tab}end${tab}SS_OK${tab}from 2$" "$tmp/g.out" && ok || ko "from 2 beta_v 100: a branch back to 100"
grep -q "^3${tab}kappa_p${tab}.*${tab}from 1$" "$tmp/g.out" && ok || ko "from 1 kappa_p: a branch in kappa_p"
# orbit 2 is the cycle of label 2, the grazing end: its period and stick
# duration are the label's row's, digit for digit (the stick duration at a
# grazing is ill-conditioned in the parameter, so not pinned beyond 4
# digits: 1e-10 in beta_v moves it by 1e-7)
lab2=$(awk -F'\t' '$1 == 2 && $4 == "grazing" { print $7 "\t" $8 }' "$tmp/g.out")
grep -q "^9\.93762547[0-9]*${tab}1\.9992[0-9]*${tab}" "$tmp/g.out" \
    && [ -n "$lab2" ] && grep -q "^$lab2${tab}" "$tmp/g.out" \
    && ok || ko "orbit 2: the grazing cycle"
printf 'set J_T 500\nset kappa_p 50\nset kappa_i 750\ncontinue beta_v 0 300\nfrom 2\n' >"$tmp/g3.in"
sh_run g3
[ "$rc" = 1 ] && grep -q 'label 2 is where branch 1 ends, at a grazing (beta_v = 130.2576' "$tmp/g3.err" && grep -q 'curve 2 NAME A B' "$tmp/g3.err" && ! grep -q '^3' "$tmp/g3.out" && ok || ko "from at a grazing end: explained, no one-point branch"
printf 'from 1\n' >"$tmp/g2.in"
sh_run g2
[ "$rc" = 1 ] && grep -q "from: no label '1'" "$tmp/g2.err" && ok || ko "from: no such label"

# from LABEL at a period doubling (issue 24.3): the doubled cycle (two
# returns, twice the period), on the side where it exists; a target on
# the other side is refused with the side named; orbit at one of its
# labels is a cycle of P o P (its period the label's).
cat >"$tmp/pd.in" <<'EOF'
set kappa_p 50
set kappa_i 750
continue J_B 446 1
from 2
orbit 5
branches
EOF
sh_run pd
[ "$rc" = 0 ] && ok || { ko "from PD: status $rc"; cat "$tmp/pd.err"; }
awk -F'\t' '$1 == 2 && $4 == "period-doubling" && $6 > 82.651 && $6 < 82.653 { p = $7 }
    $1 == 4 && $4 == "start" && p { if ($7 > 1.999 * p && $7 < 2.001 * p && $12 == "stick slip+ stick slip+") good = 1 }
    END { exit !good }' "$tmp/pd.out" && ok || ko "from PD: the doubled cycle starts at twice the period"
grep -q "from 2 (doubled)\$" "$tmp/pd.out" && ok || ko "from PD: branches names the doubled branch"
lab5=$(awk -F'\t' '$1 == 5 { print $7 }' "$tmp/pd.out")
[ -n "$lab5" ] && grep -q "^$lab5${tab}.*${tab}stick slip+ stick slip+${tab}" "$tmp/pd.out" && ok || ko "orbit 5: the doubled cycle's period"
grep -q 'period doubling (multiplier -1); the doubled cycle (2 returns' "$tmp/pd.err" && ok || ko "from PD: the switch noted"
printf 'set kappa_p 50\nset kappa_i 750\ncontinue J_B 446 1\nfrom 2 J_B 40\n' >"$tmp/pd2.in"
sh_run pd2
[ "$rc" = 1 ] && grep -q 'exists on the side above J_B = 82.65' "$tmp/pd2.err" && ok || ko "from PD toward the wrong side: refused, the side named"
printf 'set kappa_p 50\nset kappa_i 750\ncontinue J_B 446 1\nfrom 2\ncurve 5 W 1e5 2e5\n' >"$tmp/pd3.in"
sh_run pd3
[ "$rc" = 1 ] && grep -q 'cycles of 2 returns' "$tmp/pd3.err" && ok || ko "curve on a doubled branch: refused"

# Step settings ds, dsmin, dsmax (AUTO's DS, DSMIN, DSMAX): shown, used
# (a larger step reaches further in as many points), checked together.
cat >"$tmp/ds.in" <<'EOF'
set kappa_p 50
set kappa_i 750
show ds dsmin dsmax
continue J_B 446 1 4
set ds 0.2
set dsmax 0.2
continue J_B 446 1 4
branches
EOF
sh_run ds
[ "$rc" = 0 ] && ok || { ko "ds: status $rc"; cat "$tmp/ds.err"; }
grep -q "^ds${tab}0.050000000000000003$" "$tmp/ds.out" && grep -q "^dsmin${tab}9.9999999999999995e-08$" "$tmp/ds.out" && grep -q "^dsmax${tab}0.5$" "$tmp/ds.out" && ok || ko "show ds dsmin dsmax: the library's defaults"
awk -F'\t' '$1 == 1 && $2 == "J_B" { a = $6 } $1 == 2 && $2 == "J_B" { b = $6 } END { exit !(a > b + 10) }' "$tmp/ds.out" && ok || ko "set ds: a larger step goes further"
printf 'set kappa_p 50\nset kappa_i 750\nset dsmax 0.01\ncontinue J_B 446 1 4\n' >"$tmp/ds2.in"
sh_run ds2
[ "$rc" = 1 ] && grep -q 'ds = 0.05 is not within \[dsmin, dsmax\]' "$tmp/ds2.err" && ok || ko "ds outside [dsmin, dsmax]: refused"
printf 'set kappa_p 50\nset kappa_i 750\nmodel smooth\ncontinue beta_v 100 400 3\nset ds 0.2\nset dsmax 0.2\ncontinue beta_v 100 400 3\n' >"$tmp/ds4.in"
sh_run ds4
# (smooth branches are kept: their ends are labelled rows, value in column 6)
[ "$rc" = 0 ] && awk -F'\t' '$4 == "end" { e[$2] = $6 } END { exit !(e[2] > e[1] + 3) }' "$tmp/ds4.out" && ok || ko "set ds: the smooth model's continuation takes the steps too"
printf 'set ds -1\n' >"$tmp/ds3.in"
sh_run ds3
[ "$rc" = 1 ] && grep -q "ds '-1'" "$tmp/ds3.err" && ok || ko "set ds -1: refused"

# save writes a script that replays the session exactly (stdout
# identical), through a pipe and through load; failed commands are left
# out, load's commands are logged one by one.
cat >"$tmp/h1.scr" <<'EOF'
set J_T 500
set kappa_p 50
EOF
cat >"$tmp/h.in" <<EOF
load $tmp/h1.scr
set kappa_i 750
set nosuch 3
eig
simulate 25
continue beta_v 0 300
from 2 beta_v 50 10
special
branches
show
save $tmp/h.save
EOF
sh_run h --keep-going
[ "$rc" = 1 ] && ok || ko "save session: status $rc (one command failed)"
grep -q nosuch "$tmp/h.save" && ko "save: a failed command logged" || ok
grep -q '^load' "$tmp/h.save" && ko "save: load logged instead of its commands" || ok
grep -q '^set J_T 500$' "$tmp/h.save" && ok || ko "save: load's commands logged"
"$S" shell <"$tmp/h.save" >"$tmp/h.replay" 2>"$tmp/h.replay.err"
[ "$?" = 0 ] && ok || ko "replay: status"
cmp -s "$tmp/h.out" "$tmp/h.replay" && ok || ko "replay through a pipe: output differs"
printf 'load %s\n' "$tmp/h.save" >"$tmp/h2.in"
sh_run h2
cmp -s "$tmp/h.out" "$tmp/h2.out" && ok || ko "replay through load: output differs"
printf 'save /nonexistent/dir/x\n' >"$tmp/h3.in"
sh_run h3
[ "$rc" = 1 ] && grep -q "SS_EIO: cannot write '/nonexistent/dir/x'" "$tmp/h3.err" && ok || ko "save to an unwritable place"
printf 'load /nonexistent/x\n' >"$tmp/h4.in"
sh_run h4
[ "$rc" = 1 ] && ok || ko "load of a missing file"
# Options give the initial state, and save starts with it.
printf 'show kappa_p\nsave %s/h5.save\n' "$tmp" >"$tmp/h5.in"
sh_run h5 -s kappa_p=50 --rule static
grep -q "^kappa_p${tab}50$" "$tmp/h5.out" && grep -q '^set kappa_p 50$' "$tmp/h5.save" && grep -q '^rule static$' "$tmp/h5.save" && ok || ko "options and save"

# SIGINT stops a running continuation, keeping its points; a script
# stops with status 130.
cat >"$tmp/i.in" <<'EOF'
set J_T 500
set kappa_p 50
set kappa_i 750
set max_points 1000000
continue W 100000 1e12
show W
EOF
"$S" shell <"$tmp/i.in" >"$tmp/i.out" 2>"$tmp/i.err" &
pid=$!
sleep 1
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" = 130 ] && ok || ko "SIGINT in a script: status $rc != 130"
grep -q 'SS_EINTERRUPT' "$tmp/i.err" && grep -q 'regular points kept' "$tmp/i.err" && ok || ko "SIGINT: points kept"
grep -q "${tab}end${tab}W${tab}" "$tmp/i.out" && ok || ko "SIGINT: the branch's end labelled"
grep -q '^W' "$tmp/i.out" && ko "SIGINT: the script went on" || ok

# plot: a PDF with pdfcairo; no DISPLAY and no file is an error.
if command -v gnuplot >/dev/null 2>&1; then
    cat >"$tmp/j.in" <<EOF
set J_T 500
set kappa_p 50
set kappa_i 750
continue beta_v 0 300
plot branch to $tmp/x.pdf
plot orbit 2 to $tmp/o.pdf
plot trajectory 20 to $tmp/t.pdf
plot returnmap 10 to $tmp/r.pdf
EOF
    sh_run j
    [ "$rc" = 0 ] && ok || { ko "plot: status $rc"; cat "$tmp/j.err"; }
    for f in x o t r; do
        [ "$(head -c 4 "$tmp/$f.pdf" 2>/dev/null)" = "%PDF" ] && ok || ko "plot: $f.pdf is no PDF"
    done
    ls "$tmp" | grep -q '\.tmp\.' && ko "plot: temporary file left" || ok
    # the format from the extension; another refused by name; the files'
    # mode 0666 less the umask (plots and save); a missing directory named
    cat >"$tmp/j4.in" <<EOF2
set J_T 500
set kappa_p 50
set kappa_i 750
continue beta_v 0 300
plot branch to $tmp/x.png
plot returnmap 10 to $tmp/r.SVG
save $tmp/j4.save
EOF2
    (umask 022 && sh_run j4)
    [ "$(od -An -c -N4 "$tmp/x.png" | tr -d ' ')" = '211PNG' ] && ok || ko "plot to x.png: no PNG"
    head -c 5 "$tmp/r.SVG" | grep -q '<?xml' && grep -q '<svg' "$tmp/r.SVG" && ok || ko "plot to r.SVG: no SVG"
    grep -q '>τ</tspan><tspan[^>]*>n+1</tspan>' "$tmp/r.SVG" && ! grep -q 'tau_\|_{' "$tmp/r.SVG" && ok || ko "plot returnmap: tau_{n+1} printed literally"
    [ "$(stat -c %a "$tmp/x.png")" = 644 ] && [ "$(stat -c %a "$tmp/j4.save")" = 644 ] && ok || ko "plot and save: mode $(stat -c %a "$tmp/x.png") $(stat -c %a "$tmp/j4.save") under umask 022"
    printf 'set J_T 500\nset kappa_p 50\nset kappa_i 750\ncontinue beta_v 0 300\nplot branch to %s/u.pdf\nsave %s/u.save\n' "$tmp" "$tmp" >"$tmp/j5.in"
    (umask 027 && sh_run j5)
    [ "$(stat -c %a "$tmp/u.pdf")" = 640 ] && [ "$(stat -c %a "$tmp/u.save")" = 640 ] && ok || ko "plot and save: mode under umask 027"
    printf 'set J_T 500\nset kappa_p 50\nset kappa_i 750\ncontinue beta_v 0 300\nplot branch to %s/x.jpg\n' "$tmp" >"$tmp/j6.in"
    sh_run j6
    [ "$rc" = 1 ] && grep -q "'$tmp/x.jpg': the format comes from the extension: .pdf, .png or .svg" "$tmp/j6.err" && [ ! -e "$tmp/x.jpg" ] && ok || ko "plot to x.jpg: refused by name"
    printf 'set J_T 500\nset kappa_p 50\nset kappa_i 750\ncontinue beta_v 0 300\nplot branch to %s/nodir/x.pdf\n' "$tmp" >"$tmp/j7.in"
    sh_run j7
    [ "$rc" = 1 ] && grep -q "the directory '$tmp/nodir' does not exist" "$tmp/j7.err" && ok || ko "plot to a missing directory: named"
    # the legend names each branch once, on a part drawn; labels are
    # placed one each (set label), stacked where they would overprint
    printf 'set kappa_p 50\nset kappa_i 750\ncontinue J_B 446 1\nfrom 2\nplot branch to %s/pd.svg\n' "$tmp" >"$tmp/j8.in"
    sh_run j8
    [ "$rc" = 0 ] && [ "$(grep -c '<title>branch [0-9]' "$tmp/pd.svg")" = 2 ] && grep -q 'branch 2 (doubled)' "$tmp/pd.svg" && ok || ko "plot branch: one key entry per branch"
    # labels 4 and 5 (the doubled branch's start and its grazing end, 0.07
    # apart in J_B) do not overprint: a line apart at least
    awk '/transform="translate\(/ { t = $0 } />[45]<\/tspan><\/text>/ {
            match(t, /translate\([0-9.]+,[0-9.]+\)/); split(substr(t, RSTART + 10, RLENGTH - 11), xy, ",")
            y[++n] = xy[2] }
        END { d = y[1] - y[2]; if (d < 0) d = -d; exit !(n == 2 && d >= 12) }' "$tmp/pd.svg" && ok || ko "plot branch: labels 4 and 5 overprint"
    printf 'plot trajectory\n' >"$tmp/j2.in"
    sh_run j2
    [ "$rc" = 1 ] && grep -q 'no DISPLAY' "$tmp/j2.err" && ok || ko "plot without DISPLAY or file"
    printf 'plot branch to %s/y.pdf\n' "$tmp" >"$tmp/j3.in"
    sh_run j3
    [ "$rc" = 1 ] && [ ! -e "$tmp/y.pdf" ] && ok || ko "plot branch without branches"
else
    echo "SKIP: plot tests (no gnuplot)"
fi

# Usage of the command itself.
"$S" shell --help >"$tmp/l.out" 2>&1 && grep -q '^usage: stickslip shell' "$tmp/l.out" && ok || ko "shell --help"
"$S" shell script.txt </dev/null >"$tmp/l.out" 2>"$tmp/l.err"
[ "$?" = 2 ] && [ ! -s "$tmp/l.out" ] && grep -q 'stickslip shell < script.txt' "$tmp/l.err" && ok || ko "shell FILE: usage error"
"$S" </dev/null >"$tmp/l.out" 2>&1
[ "$?" = 2 ] && grep -q '^usage: stickslip COMMAND' "$tmp/l.out" && ok || ko "stickslip alone, not on a terminal: usage"

# Help and quit.
printf 'help\nhelp continue\nquit\nshow k\n' >"$tmp/k.in"
sh_run k
[ "$rc" = 0 ] && ok || ko "help/quit: status $rc"
grep -q '^  continue NAME A B' "$tmp/k.out" && grep -q '^continue NAME A B \[N\]' "$tmp/k.out" && ok || ko "help text"
grep -q "^k${tab}" "$tmp/k.out" && ko "quit did not stop" || ok

# The smooth model's branches are kept as the piecewise model's are (the
# cycle-model table behind continue, from and orbit): branches lists it,
# special labels its fold (AUTO-07p: 258.94104951), orbit LABEL prints
# that cycle and from LABEL goes on from it.
cat >"$tmp/sm.in" <<'EOF'
set kappa_p 50
set kappa_i 750
set beta_v 100
model smooth
continue beta_v 100 400 80
branches
special
orbit 2
from 1 beta_v 200 5
branches
EOF
sh_run sm
[ "$rc" = 0 ] && ok || ko "smooth branch: status $rc"
grep -q "^1${tab}beta_v${tab}[0-9]*${tab}1${tab}100${tab}" "$tmp/sm.out" && ok || ko "smooth branch: not listed by branches"
grep -q "^2${tab}1${tab}[0-9]*${tab}fold${tab}beta_v${tab}258\.941049" "$tmp/sm.out" && ok || ko "smooth branch: fold not labelled"
grep -q "^9\.6519602" "$tmp/sm.out" && ok || ko "smooth branch: orbit 2 (the fold's period)"
# (from the start label; from the fold itself, where Newton at a fixed
# beta_v is singular, the pseudo-terminal tests below)
grep -q "^2${tab}beta_v${tab}5${tab}0${tab}100${tab}.*from 1$" "$tmp/sm.out" && ok || ko "smooth branch: from 1"

# from LABEL NAME B at a smooth fold, in another parameter: a fold of the
# beta_v branch is one in k too (the cycle's Jacobian is singular there
# whichever parameter is free; on main Newton at fixed k failed with
# SS_EMAXITER), so the k branch leaves it to one side only, found first:
# toward k = 500 it starts on the fold's cycle (its period 9.6519602099
# to 5e-11) and reaches 500; toward 300, below it, it is refused, named.
cat >"$tmp/fk.in" <<'EOF'
set kappa_p 50
set kappa_i 750
model smooth
continue beta_v 0 300 hopf
from 2 k 500
from 2 k 300
EOF
sh_run fk --keep-going
[ "$rc" = 1 ] && ok || ko "smooth fold in k: status $rc (one refusal)"
grep -q "^4${tab}2${tab}1${tab}start${tab}k${tab}315${tab}9\.65196021" "$tmp/fk.out" && ok || ko "smooth fold in k: branch 2 not from the fold's cycle"
grep -q "^5${tab}2${tab}[0-9]*${tab}end${tab}k${tab}500${tab}" "$tmp/fk.out" && ok || ko "smooth fold in k: branch 2 not to 500"
grep -q "from the fold at k = 315 the branch in k lies above it, where the target 300 is not" "$tmp/fk.err" && ok || ko "smooth fold in k: toward 300 not refused: $(cat "$tmp/fk.err")"

# ---- through a pseudo-terminal -----------------------------------------

PY=$(command -v python3)
if [ -z "$PY" ]; then
    echo "SKIP: pseudo-terminal tests (no python3)"
else
    # pty STEPS NAME [ARGS...]: transcript in $tmp/NAME.tty, each line as
    # the terminal shows it: what follows its last CR.  (Readline echoes
    # keys one by one or, when several are waiting, redraws the whole line
    # after a CR, as the keys happen to arrive: "stickslip> show kappa_"
    # either way on the screen.)
    cr=$(printf '\r')
    pty() {
        steps=$1 name=$2; shift 2
        "$PY" "$here/shell/pty_drive.py" "$steps" "$tmp/$name.raw" "$@"
        rc=$?
        sed "s/$cr*\$//; s/.*$cr//" <"$tmp/$name.raw" >"$tmp/$name.tty"
    }
    cat >"$tmp/p.steps" <<'EOF'
expect stickslip> 
send show kapp\t
expect show kappa_
send \t
expect kappa_i +kappa_p
send p\n
expect kappa_p\t750
expect stickslip> 
send set nosuch 1\n
expect unknown name 'nosuch'
expect stickslip> 
send show J_B\n
expect J_B\t446
expect stickslip> 
send set kappa_p 5
expect set kappa_p 5
send \x03
expect stickslip> 
send show kappa_p\n
expect kappa_p\t750
expect stickslip> 
send rule st\t
expect rule static
send \n
expect stickslip> 
send show ru\t\n
expect rule\tstatic
expect stickslip> 
send quit\n
eof
EOF
    rm -f "$STICKSLIP_HISTORY"
    pty "$tmp/p.steps" p "$S" shell
    [ "$rc" = 0 ] && ok || { ko "pty: status $rc"; cat "$tmp/p.tty"; }
    grep -q '^stickslip> show kappa_$' "$tmp/p.tty" && ok || ko "pty: kapp TAB completes to kappa_"
    grep -q 'kappa_i  *kappa_p' "$tmp/p.tty" && ok || ko "pty: TAB lists kappa_i kappa_p"
    grep -q "^kappa_p${tab}750$" "$tmp/p.tty" && ok || ko "pty: completed command ran"
    grep -q "^J_B${tab}446$" "$tmp/p.tty" && ok || ko "pty: session kept after a failing command"
    grep -q '^stickslip> set kappa_p 5^C$' "$tmp/p.tty" && ok || ko "pty: Ctrl-C at the prompt"
    grep -q "^kappa_p${tab}5$" "$tmp/p.tty" && ko "pty: Ctrl-C ran the line" || ok
    grep -q "^rule${tab}static$" "$tmp/p.tty" && ok || ko "pty: rule and show words completed"
    # history: the lines entered, not the one cleared by Ctrl-C
    printf 'show kappa_p\nset nosuch 1\nshow J_B\nshow kappa_p\nrule static \nshow rule \nquit\n' | cmp -s - "$STICKSLIP_HISTORY" && ok || { ko "pty: history file"; cat "$STICKSLIP_HISTORY"; }

    # history from the previous session: Up-arrow (ESC [ A) twice recalls
    # "show rule " (a completed word ends in a space)
    cat >"$tmp/q.steps" <<'EOF'
expect stickslip> 
send \x1b[A\x1b[A
send \n
expect rule\tpaper
expect stickslip> 
send \x04
eof
EOF
    pty "$tmp/q.steps" q "$S" shell
    [ "$rc" = 0 ] && ok || { ko "pty: history recall: status $rc"; cat "$tmp/q.tty"; }

    # TAB completes labels after from, orbit and curve (issue 24.5); from
    # at a grazing end explains instead of a one-point branch
    # (before Ctrl-C, each TAB's list and the line redrawn after it are
    # awaited: Ctrl-C sent while the second TAB was still being answered
    # raced with it, and the expect for "kappa_^C" then waited in vain)
    cat >"$tmp/lab.steps" <<'EOS'
expect stickslip> 
send set J_T 500\n
expect stickslip> 
send set kappa_p 50\n
expect stickslip> 
send set kappa_i 750\n
expect stickslip> 
send continue beta_v 0 300\n
expect branch 1: 49 points
expect stickslip> 
send orbit \t\t
expect 1 +2
send 2\n
expect period\t9\.937625472\r?\n
expect sequence\tstick slip\+
expect mult3_trivial\t1
expect stickslip> 
send show dsmin\n
expect dsmin\t1e-07\r?\n
expect stickslip> 
send from \t\t
expect 1 +2
send 2\n
expect where branch 1 ends, at a grazing
expect stickslip> 
send curve 2 kappa_\t
expect kappa_i +kappa_p *\r?\nstickslip> curve 2 kappa_
send \t
expect kappa_i +kappa_p *\r?\nstickslip> curve 2 kappa_
send \x03
expect \^C
expect stickslip> 
send \x04
eof
EOS
    pty "$tmp/lab.steps" lab "$S" shell
    [ "$rc" = 0 ] && ok || { ko "pty: labels completed: status $rc"; cat "$tmp/lab.tty"; }
    grep -q 'curve 2 kappa_$' "$tmp/lab.tty" && ok || ko "pty: curve LABEL NAME completed"
    grep -q '^stickslip> curve 2 kappa_^C$' "$tmp/lab.tty" && ok || ko "pty: Ctrl-C after completions"

    # from LABEL on the smooth model's branch (collocation) at its fold
    # and at its Hopf point: the driver restarted there (the model's
    # resume), not Newton at the label's beta_v, which is singular at the
    # fold (it failed with SS_EMAXITER) and has no cycle at the Hopf
    # point.  From the fold the new branch goes on past it, down to 0, as
    # branch 1 did (no fold found again, its end branch 1's: period
    # 10.68768922); from the Hopf point it rises to the same fold
    # (AUTO-07p: 258.94104951); a target beyond the fold, where no cycle
    # of the branch exists, is refused with the reason.
    cat >"$tmp/fc.steps" <<'EOS'
expect stickslip> 
send set kappa_p 50\n
expect stickslip> 
send set kappa_i 750\n
expect stickslip> 
send model smooth\n
expect stickslip> 
send continue beta_v 0 300 hopf\n
expect branch 1: [0-9]+ points
expect stickslip> 
send from 2\n
expect label 2: fold; the branch goes on past it, toward 0
expect branch 2: [0-9]+ points
expect stickslip> 
send from 1 beta_v 300\n
expect branch 3: [0-9]+ points
expect stickslip> 
send from 2 beta_v 300\n
expect past the fold the branch goes on below
expect stickslip> 
send \x04
eof
EOS
    pty "$tmp/fc.steps" fc "$S" shell
    [ "$rc" = 0 ] && ok || { ko "pty: from a smooth fold and Hopf point: status $rc"; cat "$tmp/fc.tty"; }
    grep -q "^2${tab}1${tab}[0-9]*${tab}fold${tab}beta_v${tab}258\.9410495${tab}9\.65196021${tab}" "$tmp/fc.tty" && ok || ko "pty: smooth branch 1's fold"
    grep -q "^4${tab}2${tab}1${tab}start${tab}beta_v${tab}258\.9410495${tab}9\.65196021${tab}" "$tmp/fc.tty" && ok || ko "pty: from the fold: branch 2 starts at the fold"
    grep -q "^[0-9]*${tab}2${tab}[0-9]*${tab}fold${tab}" "$tmp/fc.tty" && ko "pty: from the fold: the fold found again" || ok
    grep -q "^5${tab}2${tab}[0-9]*${tab}end${tab}beta_v${tab}0${tab}10\.68768922${tab}" "$tmp/fc.tty" && ok || ko "pty: from the fold: branch 2 not down to 0 past it"
    grep -q "^6${tab}3${tab}1${tab}start${tab}beta_v${tab}37\.25051038${tab}" "$tmp/fc.tty" &&
        grep -q "^7${tab}3${tab}[0-9]*${tab}fold${tab}beta_v${tab}258\.9410495${tab}9\.65196021${tab}" "$tmp/fc.tty" &&
        ok || ko "pty: from the Hopf point: branch 3 to the fold"

    # on a terminal, numbers at 10 digits and orbit's 17 fields one a line,
    # within 80 columns (a pipe keeps %.17g: the tests above)
    printf 'eof\n' >"$tmp/o.steps"
    pty "$tmp/o.steps" o "$S" orbit -s kappa_p=50 -s kappa_i=750
    [ "$rc" = 0 ] && grep -q "^period${tab}10\.55119073$" "$tmp/o.tty" \
        && grep -q "^mult2_re${tab}-0\.6134380638$" "$tmp/o.tty" \
        && [ "$(wc -l <"$tmp/o.tty")" = 18 ] \
        && awk '{ gsub(/\t/, "        "); if (length($0) > 80) exit 1 }' "$tmp/o.tty" \
        && ok || { ko "pty: orbit on a terminal"; cat "$tmp/o.tty"; }
    "$S" orbit -s kappa_p=50 -s kappa_i=750 | grep -q "^10\.551190730542789${tab}" && ok || ko "orbit to a pipe: one row, %.17g"

    # an unwritable history file is no failure; HOME's default location
    cat >"$tmp/r.steps" <<'EOF'
expect stickslip> 
send show W\n
expect W\t100000
expect stickslip> 
send \x04
eof
EOF
    STICKSLIP_HISTORY=/nonexistent/dir/history pty "$tmp/r.steps" r "$S" shell
    [ "$rc" = 0 ] && ok || ko "pty: unwritable history: status $rc"
    mkdir "$tmp/home"
    HOME=$tmp/home STICKSLIP_HISTORY= pty "$tmp/r.steps" r2 "$S" shell
    [ "$rc" = 0 ] && grep -q '^show W$' "$tmp/home/.stickslip_history" && ok || ko "pty: ~/.stickslip_history"

    # `stickslip` alone on a terminal opens the shell
    pty "$tmp/r.steps" r3 "$S"
    [ "$rc" = 0 ] && ok || ko "pty: stickslip alone opens the shell"

    # Ctrl-C during a continuation: back at the prompt with its points;
    # save then replays the same branch (stopped after as many points).
    cat >"$tmp/s.steps" <<EOF
expect stickslip> 
send set J_T 500\n
send set kappa_p 50\n
send set kappa_i 750\n
send set max_points 1000000\n
send continue W 100000 1e12\n
expect continue: [0-9]+ points, at 
send \x03
expect interrupted: [0-9]+ regular points kept
expect stickslip> 
send special\n
expect stickslip> 
send branches\n
expect SS_EINTERRUPT
expect stickslip> 
send save $tmp/s.save\n
expect stickslip> 
send quit\n
eof
EOF
    pty "$tmp/s.steps" s "$S" shell
    [ "$rc" = 0 ] && ok || { ko "pty: interrupted continuation: status $rc"; cat "$tmp/s.tty"; }
    grep -q '^continue W 100000 1e12 [0-9][0-9]* interrupted$' "$tmp/s.save" && ok || ko "pty: interrupted continuation logged with its point count"
    "$S" shell <"$tmp/s.save" >"$tmp/s.replay" 2>/dev/null
    sed 's/\^C//g' "$tmp/s.tty" | grep -E '^(#|[0-9])' >"$tmp/s.tty.tab"
    # (the terminal's numbers at 10 digits, the pipe's at 17)
    grep -E '^(#|[0-9])' "$tmp/s.replay" | awk -F'\t' -v OFS='\t' '{
        for (i = 1; i <= NF; i++)
            if ($i ~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) $i = sprintf("%.10g", $i)
        print }' >"$tmp/s.replay.tab"
    [ -s "$tmp/s.tty.tab" ] && cmp -s "$tmp/s.tty.tab" "$tmp/s.replay.tab" && ok || { ko "pty: replay of the interrupted branch differs"; diff "$tmp/s.tty.tab" "$tmp/s.replay.tab" | head; }

    # a curve stopped by Ctrl-C is logged with the points it kept each
    # way, and its replay prints exactly those (issue 24.2)
    cat >"$tmp/cv.steps" <<EOF2
expect stickslip> 
send set J_T 500\n
send set kappa_p 50\n
send set kappa_i 750\n
send continue beta_v 0 300\n
expect branch 1
expect stickslip> 
send curve 2 kappa_i 1 1e9 1000000\n
expect curve: [0-9]+ points, at \\(
send \x03
expect interrupted: [0-9]+ points kept
expect stickslip> 
send save $tmp/cv.save\n
expect stickslip> 
send simulate 1e9\n
expect simulate: t = [0-9.e+]+ s, [0-9]+ events \\(Ctrl-C stops\\)
send \x03
expect SS_EINTERRUPT: interrupted at t = 
expect stickslip> 
send quit\n
eof
EOF2
    pty "$tmp/cv.steps" cv "$S" shell
    [ "$rc" = 0 ] && ok || { ko "pty: interrupted curve: status $rc"; cat "$tmp/cv.tty"; }
    grep -q '^curve 2 kappa_i 1 1e9 1000000 interrupted [0-9][0-9]* [0-9][0-9]*$' "$tmp/cv.save" && ok || { ko "pty: interrupted curve logged with its point counts"; cat "$tmp/cv.save"; }
    "$S" shell <"$tmp/cv.save" >"$tmp/cv.replay" 2>/dev/null
    sed 's/\^C//g' "$tmp/cv.tty" | grep -E '^(#|[0-9])' | awk -F'\t' 'NF == 8' >"$tmp/cv.tty.tab"
    grep -E '^(#|[0-9])' "$tmp/cv.replay" | awk -F'\t' -v OFS='\t' 'NF == 8 {
        for (i = 1; i <= NF; i++)
            if ($i ~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) $i = sprintf("%.10g", $i)
        print }' >"$tmp/cv.replay.tab"
    [ "$(wc -l <"$tmp/cv.tty.tab")" -gt 10 ] && cmp -s "$tmp/cv.tty.tab" "$tmp/cv.replay.tab" && ok || { ko "pty: replay of the interrupted curve differs"; diff "$tmp/cv.tty.tab" "$tmp/cv.replay.tab" | head -5; }
fi

echo "shell: $pass passed, $fail failed"
[ "$fail" = 0 ]
