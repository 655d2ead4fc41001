#!/bin/sh
# tests/readme.sh: the README runs as written.  Every example command in
# README.md's code blocks (indented lines that begin with `stickslip`,
# `build/stickslip`, `$ build/stickslip` or `parallel`, with `\`
# continuation lines) is run, in the order of the README, in one empty
# directory, with the program under test for `stickslip`; each must exit
# with status 0.  Where the README shows a command's output (the lines
# after a `$ ` command, up to a blank line or the next command), the output
# must be that: the same lines and fields, numbers equal to 1e-12 relative
# (the last bits follow the compiler, the README's digits are those of
# today's build).
#
# Two lines cannot run here as written, and the README says how this test
# runs them: the GNU parallel line without its hosts (`-S host1,host2`),
# and the SLURM task line once for each SLURM_ARRAY_TASK_ID from 0 to 31.
# `make report` and `make check` are not run: they are what runs this test.
# The README must also be whole: no line of a merge's conflict markers.
#
#   sh tests/readme.sh build/stickslip [README.md]
S=${1:-build/stickslip}
case $S in /*) ;; *) S=$(pwd)/$S ;; esac
R=${2:-README.md}
case $R in /*) ;; *) R=$(pwd)/$R ;; esac
[ -x "$S" ] || { echo "readme: no program $S"; echo "readme: 0 passed, 1 failed"; exit 1; }
pass=0 fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/run"
bin=$(dirname "$S")
ln -s "$S" "$tmp/stickslip"

# The commands, one per record: "C\t<command>" or "O\t<output line>".
awk '
    function flush() { if (cmd != "") print "C\t" cmd; cmd = "" }
    /^    / {
        line = $0; sub(/^ +/, "", line)
        if (cont) { sub(/^ +/, "", line); cmd = cmd " " line;
            cont = sub(/ *\\$/, "", cmd); if (!cont) flush(); next }
        shown = 0
        if (line ~ /^\$ /) { sub(/^\$ /, "", line); shown = 1 }
        if (line ~ /^(build\/)?stickslip / || line ~ /^parallel /) {
            flush(); cmd = line; out = shown
            cont = sub(/ *\\$/, "", cmd); if (!cont) flush(); next }
        if (out) { print "O\t" line; next }
        next
    }
    { flush(); out = 0; cont = 0 }
    END { flush() }
' "$R" >"$tmp/cmds"
n=$(grep -c '^C' "$tmp/cmds")
[ "$n" -ge 10 ] && ok || ko "only $n commands found in $R"

# Compare shown output (expected, $1) with the actual ($2), field by field.
same_output() {
    awk -F'\t' 'NR == FNR { want[++nw] = $0; next } { got[++ng] = $0 }
        END {
            if (nw != ng) { print "lines: " ng " != " nw; exit 1 }
            for (i = 1; i <= nw; i++) {
                a = split(want[i], w, "\t"); b = split(got[i], g, "\t")
                if (a != b) { print "line " i ": fields"; exit 1 }
                for (j = 1; j <= a; j++) {
                    if (w[j] == g[j]) continue
                    if (w[j] ~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/ && g[j] ~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) {
                        d = w[j] - g[j]; if (d < 0) d = -d
                        s = w[j] < 0 ? -w[j] : w[j]
                        if (d <= 1e-12 * s) continue
                    }
                    print "line " i " field " j ": " g[j] " != " w[j]; exit 1
                }
            }
        }' "$1" "$2"
}

run_one() { # the command, with stickslip the program under test
    (cd "$tmp/run" && PATH="$tmp:$PATH" && export PATH && eval "$1")
}

exec 3<"$tmp/cmds"
pending="" want="$tmp/want"
check_pending() {
    [ -n "$pending" ] || return
    if [ -s "$want" ]; then
        why=$(same_output "$want" "$tmp/got") && ok \
            || ko "README output of '$pending': $why"
    fi
    pending=""
    : >"$want"
}
: >"$want"
while IFS= read -r rec <&3; do
    kind=${rec%%"	"*} text=${rec#*"	"}
    if [ "$kind" = O ]; then
        printf '%s\n' "$text" >>"$want"
        continue
    fi
    check_pending
    cmd=$(printf '%s' "$text" | sed -e 's|^build/stickslip |stickslip |' \
        -e 's|^parallel -S [^ ]* |parallel |')
    case $cmd in
    *'${SLURM_ARRAY_TASK_ID}'*)
        bad=0
        for id in $(seq 0 31); do
            SLURM_ARRAY_TASK_ID=$id run_one "$cmd" >/dev/null 2>"$tmp/err" \
                || { bad=1; break; }
        done
        [ "$bad" = 0 ] && ok || ko "README: $cmd (task $id): $(head -c 300 "$tmp/err")"
        ;;
    *)
        run_one "$cmd" >"$tmp/got" 2>"$tmp/err"
        rc=$?
        [ "$rc" = 0 ] && ok || ko "README: exit $rc: $cmd: $(head -c 300 "$tmp/err")"
        pending=$cmd
        ;;
    esac
done
check_pending
exec 3<&-
if grep -n -E '^(<<<<<<<|=======|>>>>>>>)( |$)' "$R" >"$tmp/markers"; then
    ko "README: conflict markers left by a merge: $(tr '\n' ' ' <"$tmp/markers")"
else
    ok
fi
: "$bin"

echo "readme: $pass passed, $fail failed ($n commands)"
[ "$fail" = 0 ]
