#!/bin/sh
# tests/integrity.sh CLI: output integrity under signals, on real runs.
#
# 1. -o FILE is atomic: a run killed by SIGINT, SIGTERM or SIGHUP while it
#    writes (checked: its temporary exists and grows when the signal is
#    sent) ends by that signal and leaves no FILE and no FILE.tmp.*; an
#    existing FILE keeps its old contents; a finished run's FILE equals its
#    stdout and has the mode `>` would give; a device given as FILE stays a
#    device.
# 2. `continue` keeps what it computed and --resume goes on with it: a run
#    stopped by SIGINT (-o FILE: the points so far are kept, in place) or
#    killed by SIGTERM or SIGKILL (stdout to FILE: the rows so far, maybe a
#    torn last line) is resumed, in place or into -o OUT, once or after
#    being killed again, and gives the uninterrupted run's branch: the same
#    special points in the same order, each within 1e-8 relative, the same
#    number of rows, and the rows it had kept unchanged.
# Prints "integrity: N passed, M failed"; exits non-zero on failure.
#
#   sh tests/integrity.sh build/stickslip
S=${1:-build/stickslip}
case $S in /*) ;; *) S=$(pwd)/$S ;; esac
[ -x "$S" ] || { echo "integrity: no executable $S" >&2; exit 2; }
T=$(mktemp -d) || exit 2
trap 'rm -rf "$T"' EXIT
trap 'exit 2' INT TERM
pass=0 fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }

rows() { if [ -f "$1" ]; then wc -l <"$1"; else echo 0; fi; }
size() { if [ -f "$1" ]; then wc -c <"$1"; else echo 0; fi; }
tmpname() { ls -d "$1".tmp.* 2>/dev/null | head -1; }
leftovers() { ls -d "$1" "$1".tmp.* 2>/dev/null; }

# wait_for FILE-OR-PREFIX LINES PID: until the file (or, for -o, its
# temporary) has LINES lines; 1 if the process ended first.  The process
# runs in bursts of about a millisecond and is counted while stopped
# (SIGSTOP), so that a fast run cannot outpace the polling: it is left
# stopped with LINES lines or more, and interrupt sends its signal and lets
# it go on (a stopped process acts on the signal when continued).
wait_for() {
    _w=$1 _n=$2 _p=$3 _i=0
    while [ $_i -lt 100000 ]; do
        kill -STOP "$_p" 2>/dev/null || return 1
        if [ -f "$_w" ]; then _f=$_w; else _f=$(tmpname "$_w"); fi
        [ -n "$_f" ] && [ "$(rows "$_f")" -ge "$_n" ] && return 0
        # an ended but unreaped process (state Z) still takes signals
        [ "$(cut -d' ' -f3 "/proc/$_p/stat" 2>/dev/null)" = Z ] && return 1
        kill -CONT "$_p" 2>/dev/null
        sleep 0.001
        _i=$((_i + 1))
    done
    kill -CONT "$_p" 2>/dev/null
    return 1
}
# interrupt SIG PID: the signal, then SIGCONT (the process may be stopped)
interrupt() { kill -s "$1" "$2" 2>/dev/null; kill -CONT "$2" 2>/dev/null; }

# ---- 1. -o is atomic -----------------------------------------------------
# sig NAME STATUS DELAY CMD...: start CMD -o $T/out.tsv, check that its
# temporary is being written after DELAY seconds, send NAME, check.
atomic() {
    sig=$1 want=$2 delay=$3; shift 3
    out=$T/out.tsv
    rm -f "$out" "$out".tmp.*
    "$S" "$@" -o "$out" 2>"$T/err" &
    pid=$!
    sleep "$delay"
    t=$(tmpname "$out") s1=$(size "$t")
    sleep 0.05
    s2=$(size "$t")
    kill -s "$sig" $pid
    wait $pid 2>/dev/null
    st=$?
    desc="$sig after ${delay}s: $*"
    if [ -z "$t" ] || [ "$s2" -le "$s1" ] || [ "$s1" = 0 ]; then
        ko "$desc: not caught while writing (temporary '$t', $s1 -> $s2 bytes)"
    elif [ "$st" != "$want" ]; then
        ko "$desc: status $st, not $want"
    elif [ -n "$(leftovers "$out")" ]; then
        ko "$desc: left $(leftovers "$out")"
    else
        ok
    fi
}
SIM="simulate --t-end 1e5 --dt-out 1e-3"
atomic INT 130 0.2 $SIM
atomic TERM 143 0.2 $SIM
atomic HUP 129 0.2 $SIM
atomic TERM 143 0.5 $SIM --json
atomic INT 130 0.3 poincare -s J_T=500 -s kappa_p=50 -s kappa_i=750 --returns 1e7
# (1e7 s: some 2e6 events, seconds of output, long after the signal)
atomic TERM 143 0.3 simulate --t-end 1e7 --events -s J_T=500 -s kappa_p=50 -s kappa_i=750

# an existing FILE keeps its contents when the run that replaces it dies
echo "old contents" >"$T/keep.tsv"
"$S" $SIM -o "$T/keep.tsv" 2>/dev/null &
pid=$!
sleep 0.3
kill -TERM $pid
wait $pid 2>/dev/null
[ "$(cat "$T/keep.tsv")" = "old contents" ] && [ -z "$(tmpname "$T/keep.tsv")" ] &&
    ok || ko "SIGTERM: an existing -o file was changed or a temporary left"

# a finished run: FILE is the stdout output, mode as with `>`, no temporary
"$S" simulate --t-end 5 >"$T/ref.tsv"
"$S" simulate --t-end 5 -o "$T/done.tsv"
cmp -s "$T/ref.tsv" "$T/done.tsv" && ok || ko "-o output differs from stdout"
[ "$(ls -l "$T/done.tsv" | cut -c1-10)" = "$(ls -l "$T/ref.tsv" | cut -c1-10)" ] &&
    ok || ko "-o file mode $(ls -l "$T/done.tsv" | cut -c1-10), not as with >"
[ -z "$(tmpname "$T/done.tsv")" ] && ok || ko "finished run left a temporary"

# a device stays a device (as root, rename would have replaced it)
if [ "$(id -u)" = 0 ] && mknod "$T/null" c 1 3 2>/dev/null; then
    "$S" eig -o "$T/null" && [ -c "$T/null" ] && [ -z "$(tmpname "$T/null")" ] &&
        ok || ko "-o DEVICE: the device was replaced"
else
    "$S" eig -o /dev/null && [ -c /dev/null ] && ok || ko "-o /dev/null"
fi

# ---- 2. continue: kept points and --resume ---------------------------------
G="-s J_T=500 -s kappa_p=50 -s kappa_i=750"

# same_branch REF FILE WHAT: the special points (label, param) and the row
# count of FILE are REF's, the params within 1e-8 relative.
same_branch() {
    awk -F'\t' 'NR > 1 && $7 != "-" { print $7, $1 }' "$1" >"$T/sp.ref"
    awk -F'\t' 'NR > 1 && $7 != "-" { print $7, $1 }' "$2" >"$T/sp.got"
    if [ "$(rows "$1")" != "$(rows "$2")" ]; then
        ko "$3: $(rows "$2") rows, uninterrupted $(rows "$1")"
    elif [ "$(cut -d' ' -f1 "$T/sp.ref")" != "$(cut -d' ' -f1 "$T/sp.got")" ]; then
        ko "$3: special points $(cut -d' ' -f1 "$T/sp.got" | tr '\n' ' ')," \
           "uninterrupted $(cut -d' ' -f1 "$T/sp.ref" | tr '\n' ' ')"
    elif ! paste -d' ' "$T/sp.ref" "$T/sp.got" | awk '
            { d = ($2 - $4) / ($2 < 0 ? -$2 : $2); if (d < 0) d = -d
              if (d > m) m = d }
            END { printf "%.2g\n", m > "/dev/stderr"; exit !(m <= 1e-8) }' \
            2>"$T/maxrel"; then
        ko "$3: special points differ by $(cat "$T/maxrel") relative"
    else
        ok
    fi
}

# prefix_kept KEPT FILE WHAT: FILE begins with KEPT's complete lines (wc -l
# of them) up to the last regular row among them.
prefix_kept() {
    n=$(head -n "$(rows "$1")" "$1" |
        awk -F'\t' 'NR > 1 && $7 == "-" { k = NR } END { print k + 0 }')
    if [ "$n" -lt 2 ]; then ko "$3: nothing kept before the resume"; return; fi
    head -n "$n" "$1" >"$T/kept"
    head -n "$n" "$2" | cmp -s "$T/kept" - && ok || ko "$3: kept rows were changed"
}

# branch NAME ARGS...: the uninterrupted run, then interrupted ones.
branch() {
    name=$1; shift
    A="continue $G $* --max-points 1000"
    ref=$T/$name.ref
    "$S" $A >"$ref" 2>/dev/null || { ko "$name: reference run failed"; return; }
    total=$(rows "$ref")
    k1=$((total / 4)) k2=$((total * 2 / 3))

    # SIGINT, -o FILE: stops cleanly, the points so far kept in FILE.  (A
    # SIGINT during the localisation of the branch's end is acted on only
    # once it is found: the run then ends normally, with the whole branch.)
    f=$T/$name.int
    rm -f "$f"
    "$S" $A -o "$f" 2>/dev/null &
    pid=$!
    if wait_for "$f" $k1 $pid; then
        interrupt INT $pid; wait $pid 2>/dev/null; st=$?
        if [ "$st" = 0 ] && cmp -s "$ref" "$f"; then
            # a race, not a fault: the whole branch was done before the
            # signal landed (a loaded machine); the other branches and
            # signals still test the interruption
            echo "SKIP: $name SIGINT: the run finished before the signal"
        elif [ "$st" != 130 ]; then ko "$name SIGINT: status $st, not 130"
        elif [ ! -f "$f" ] || [ -n "$(tmpname "$f")" ]; then
            ko "$name SIGINT: no kept file, or a temporary left"
        elif [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" != '\n' ] ||
             [ "$(tail -n 1 "$f" | cut -f7)" != - ]; then
            ko "$name SIGINT: the kept file does not end with a whole regular row"
        elif ! head -n "$(rows "$f")" "$ref" | cmp -s - "$f"; then
            ko "$name SIGINT: kept rows differ from the uninterrupted run's"
        else
            ok
            cp "$f" "$f.kept"
            "$S" $A --resume "$f" 2>/dev/null; st=$?
            [ "$st" = 0 ] && ok || ko "$name: resume after SIGINT: status $st"
            same_branch "$ref" "$f" "$name: SIGINT then --resume"
            prefix_kept "$f.kept" "$f" "$name: SIGINT then --resume"
            # resuming a finished table changes nothing
            cp "$f" "$f.done"
            "$S" $A --resume "$f" 2>/dev/null && same_branch "$f.done" "$f" \
                "$name: --resume of a finished table" ||
                ko "$name: --resume of a finished table failed"
            # into -o OUT: the kept file untouched, OUT the whole branch
            cp "$f.kept" "$f.kept2"
            "$S" $A --resume "$f.kept2" -o "$f.out2" 2>/dev/null; st=$?
            if [ "$st" = 0 ] && cmp -s "$f.kept" "$f.kept2"; then
                same_branch "$ref" "$f.out2" "$name: --resume FILE -o OUT"
            else
                ko "$name: --resume FILE -o OUT: status $st or FILE changed"
            fi
        fi
    else
        ko "$name SIGINT: the run ended before $k1 rows"
    fi

    # SIGTERM and SIGKILL, stdout to FILE: rows flushed as computed
    for sig in TERM KILL; do
        f=$T/$name.$sig
        rm -f "$f"
        "$S" $A >"$f" 2>/dev/null &
        pid=$!
        if wait_for "$f" $k1 $pid; then
            interrupt $sig $pid; wait $pid 2>/dev/null
            cp "$f" "$f.kept"
            "$S" $A --resume "$f" 2>/dev/null; st=$?
            [ "$st" = 0 ] && ok || ko "$name: resume after SIG$sig: status $st"
            same_branch "$ref" "$f" "$name: SIG$sig then --resume"
            prefix_kept "$f.kept" "$f" "$name: SIG$sig then --resume"
        else
            ko "$name SIG$sig: the run ended before $k1 rows"
        fi
    done

    # killed, resumed, killed again while resuming, resumed again
    f=$T/$name.twice
    "$S" $A >"$f" 2>/dev/null &
    pid=$!
    if wait_for "$f" $k1 $pid; then
        interrupt TERM $pid; wait $pid 2>/dev/null
        "$S" $A --resume "$f" 2>/dev/null &
        pid=$!
        if wait_for "$f" $k2 $pid; then
            interrupt TERM $pid; wait $pid 2>/dev/null
            "$S" $A --resume "$f" 2>/dev/null; st=$?
            [ "$st" = 0 ] && ok || ko "$name: second resume: status $st"
            same_branch "$ref" "$f" "$name: killed twice, resumed twice"
        else
            ko "$name: the resumed run ended before $k2 rows"
        fi
    else
        ko "$name twice: the run ended before $k1 rows"
    fi

    # SIGTERM, -o FILE: no file, no temporary (or, if the signal came after
    # the rename, the whole file)
    f=$T/$name.o
    "$S" $A -o "$f" 2>/dev/null &
    pid=$!
    if wait_for "$f" $k1 $pid; then
        interrupt TERM $pid; wait $pid 2>/dev/null; st=$?
        if [ "$st" = 0 ] && cmp -s "$f" "$ref" && [ -z "$(tmpname "$f")" ]; then
            # the same race as with SIGINT above: the branch was done
            echo "SKIP: $name SIGTERM -o: the run finished before the signal"
        elif [ "$st" = 143 ] && [ -z "$(tmpname "$f")" ] &&
           { [ ! -e "$f" ] || cmp -s "$f" "$ref"; }; then
            ok
        else
            ko "$name SIGTERM -o: status $st, left $(leftovers "$f")"
        fi
    else
        ko "$name SIGTERM -o: the run ended before $k1 rows"
    fi
}

# folds (W); folds and a branch end at a grazing (S_f).  The branches must
# last long enough for the polling above to land its signals mid-run: at
# Omega_0 = 5 the S_f branch (66 rows, no grazing) took some 40 ms, too
# short once the closed form got faster; at Omega_0 = 2 it has 107 rows.
branch W --param W --from 1e5 --to 1e6
branch S_f -s Omega_0=2 --param S_f --from 0.1 --to 0.5

echo "integrity: $pass passed, $fail failed"
[ "$fail" = 0 ]
