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

# state PID: the process's state letter (R, S, T stopped, Z ended but not
# reaped), empty once it is gone.
state() { cut -d' ' -f3 "/proc/$1/stat" 2>/dev/null; }

# started N CMD...: CMD in the background (pid in $pid), stopping itself
# (SIGSTOP) once it has printed and flushed its Nth row: the CLI's test
# hook STICKSLIP_TEST_STOP_AT (src/cli/cmd_continue.c).  So the signals
# below land at a known row however fast the run or loaded the machine.
started() {
    _n=$1; shift
    STICKSLIP_TEST_STOP_AT=$_n "$@" &
    pid=$!
}
# stopped PID: wait until PID has stopped itself; 1 if it ended instead
# (or had not stopped after some minutes).
stopped() {
    _i=0
    while [ $_i -lt 30000 ]; do
        case $(state "$1") in
        T|t) return 0 ;;
        Z|'') return 1 ;;
        esac
        sleep 0.01
        _i=$((_i + 1))
    done
    return 1
}
# interrupt SIG PID: the signal, then SIGCONT (a stopped process acts on
# the signal when continued)
interrupt() { kill -s "$1" "$2" 2>/dev/null; kill -CONT "$2" 2>/dev/null; }

# writing FILE PID: wait until PID has begun FILE's temporary and written to
# it again since (the run is writing, whatever the machine's load); the
# temporary's name in $t, its sizes in $s1 and $s2.  1 if PID ended first
# or nothing grew for some minutes.
writing() {
    _i=0 t= s1=0 s2=0
    while [ $_i -lt 30000 ]; do
        [ -n "$(state "$2")" ] && [ "$(state "$2")" != Z ] || return 1
        if [ -z "$t" ]; then
            t=$(tmpname "$1")
            [ -n "$t" ] && s1=$(size "$t")
            [ "$s1" -gt 0 ] || t=
        else
            s2=$(size "$t")
            [ "$s2" -gt "$s1" ] && return 0
        fi
        sleep 0.01
        _i=$((_i + 1))
    done
    return 1
}

# ---- 1. -o is atomic -----------------------------------------------------
# atomic NAME STATUS CMD...: start CMD -o $T/out.tsv, wait until its
# temporary is being written, send NAME, check.
atomic() {
    sig=$1 want=$2; shift 2
    out=$T/out.tsv
    rm -f "$out" "$out".tmp.*
    "$S" "$@" -o "$out" 2>"$T/err" &
    pid=$!
    writing "$out" $pid; w=$?
    kill -s "$sig" $pid
    wait $pid 2>/dev/null
    st=$?
    desc="$sig: $*"
    if [ "$w" != 0 ]; then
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
atomic INT 130 $SIM
atomic TERM 143 $SIM
atomic HUP 129 $SIM
atomic TERM 143 $SIM --json
atomic INT 130 poincare -s J_T=500 -s kappa_p=50 -s kappa_i=750 --returns 1e7
# (1e7 s: some 2e6 events, seconds of output, long after the signal)
atomic TERM 143 simulate --t-end 1e7 --events -s J_T=500 -s kappa_p=50 -s kappa_i=750

# an existing FILE keeps its contents when the run that replaces it dies
echo "old contents" >"$T/keep.tsv"
"$S" $SIM -o "$T/keep.tsv" 2>/dev/null &
pid=$!
writing "$T/keep.tsv" $pid; w=$?
kill -TERM $pid
wait $pid 2>/dev/null
[ "$w" = 0 ] && [ "$(cat "$T/keep.tsv")" = "old contents" ] &&
    [ -z "$(tmpname "$T/keep.tsv")" ] &&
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

    # the uninterrupted run's own table resumed: the same branch (W ends
    # where its last step landed on --to: resumed, the step from the point
    # before once stopped a rounding short and landed again, a row twice)
    cp "$ref" "$ref.resumed"
    "$S" $A --resume "$ref.resumed" 2>/dev/null &&
        same_branch "$ref" "$ref.resumed" "$name: --resume of the uninterrupted table" ||
        ko "$name: --resume of the uninterrupted table failed"

    # SIGINT, -o FILE: stops cleanly, the points so far kept in FILE.  (A
    # SIGINT during the localisation of the branch's end is acted on only
    # once it is found; the signals here land at row k1, long before.)
    f=$T/$name.int
    rm -f "$f"
    started $k1 "$S" $A -o "$f" 2>/dev/null
    if stopped $pid; then
        interrupt INT $pid; wait $pid 2>/dev/null; st=$?
        if [ "$st" != 130 ]; then ko "$name SIGINT: status $st, not 130"
        elif [ ! -f "$f" ] || [ -n "$(tmpname "$f")" ]; then
            ko "$name SIGINT: no kept file, or a temporary left"
        elif [ "$(rows "$f")" -le "$k1" ] || [ "$(rows "$f")" -ge "$total" ]; then
            ko "$name SIGINT at row $k1: $(rows "$f") rows kept of $total"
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
        started $k1 "$S" $A >"$f" 2>/dev/null
        if stopped $pid; then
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

    # a torn last line (a kill in the middle of a write): the kept rows and
    # the first 40 bytes of the next one; the resume drops the torn part
    f=$T/$name.torn
    if [ -f "$T/$name.KILL.kept" ]; then
        cp "$T/$name.KILL.kept" "$f"
        sed -n "$(($(rows "$f") + 1))p" "$ref" | cut -c1-40 | tr -d '\n' >>"$f"
        cp "$f" "$f.kept"
        "$S" $A --resume "$f" 2>/dev/null; st=$?
        [ "$st" = 0 ] && ok || ko "$name: resume of a torn line: status $st"
        same_branch "$ref" "$f" "$name: a torn line then --resume"
        prefix_kept "$f.kept" "$f" "$name: a torn line then --resume"
    fi

    # killed, resumed, killed again while resuming, resumed again
    f=$T/$name.twice
    started $k1 "$S" $A >"$f" 2>/dev/null
    if stopped $pid; then
        interrupt TERM $pid; wait $pid 2>/dev/null
        started $((k2 - k1)) "$S" $A --resume "$f" 2>/dev/null
        if stopped $pid; then
            interrupt TERM $pid; wait $pid 2>/dev/null
            [ "$(rows "$f")" -ge "$k2" ] && [ "$(rows "$f")" -lt "$total" ] &&
                ok || ko "$name: killed while resuming at $(rows "$f") rows, not $k2..$total"
            "$S" $A --resume "$f" 2>/dev/null; st=$?
            [ "$st" = 0 ] && ok || ko "$name: second resume: status $st"
            same_branch "$ref" "$f" "$name: killed twice, resumed twice"
        else
            ko "$name: the resumed run ended before $k2 rows"
        fi
    else
        ko "$name twice: the run ended before $k1 rows"
    fi

    # SIGTERM, -o FILE, mid-run: no file, no temporary
    f=$T/$name.o
    started $k1 "$S" $A -o "$f" 2>/dev/null
    if stopped $pid; then
        [ "$(rows "$(tmpname "$f")")" -gt "$k1" ] && ok ||
            ko "$name SIGTERM -o: the temporary has not $k1 rows"
        interrupt TERM $pid; wait $pid 2>/dev/null; st=$?
        if [ "$st" = 143 ] && [ -z "$(leftovers "$f")" ]; then
            ok
        else
            ko "$name SIGTERM -o: status $st, left $(leftovers "$f")"
        fi
    else
        ko "$name SIGTERM -o: the run ended before $k1 rows"
    fi
}

# folds (W); folds and a branch end at a grazing (S_f).  (The signals land
# at rows k1 and k2 through STICKSLIP_TEST_STOP_AT, so that a branch of
# tens of milliseconds is as good as a long one.)
branch W --param W --from 1e5 --to 1e6
branch S_f -s Omega_0=2 --param S_f --from 0.1 --to 0.5

echo "integrity: $pass passed, $fail failed"
[ "$fail" = 0 ]
