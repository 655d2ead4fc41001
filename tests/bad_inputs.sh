#!/bin/sh
# tests/bad_inputs.sh CLI: malformed invocations of the stickslip CLI.
#
# Each row of the table below is one invocation, with a pattern (grep -E)
# that its message must match: the message must name the input.  Every row
# must give exit status 2 (never a crash: no status >= 128, never a hang:
# 60 s at most), the message on stderr, nothing on stdout, and write
# nothing: the command runs in an empty directory and no file under the
# test's temporary tree is created, removed or changed (a refused --resume
# leaves its file as it was; a refused -o leaves no temporary).
# Prints "bad_inputs: N passed, M failed"; exits non-zero on failure.
#
#   sh tests/bad_inputs.sh build/stickslip
S=${1:-build/stickslip}
case $S in /*) ;; *) S=$(pwd)/$S ;; esac
[ -x "$S" ] || { echo "bad_inputs: no executable $S" >&2; exit 2; }

T=$(mktemp -d) || exit 2        # the tree the commands may not change
W=$(mktemp -d) || exit 2        # the test's own files
trap 'chmod -R u+w "$T" 2>/dev/null; rm -rf "$T" "$W"' EXIT
trap 'exit 2' INT TERM
mkdir "$T/cwd"
pass=0 fail=0 skip=0

# Everything under $T: names, types, sizes, checksums of regular files.
snapshot() {
    (cd "$T" && find . -print | sort && find . -type f -exec cksum {} + |
        sort)
}

run() {
    if command -v timeout >/dev/null 2>&1; then
        (cd "$T/cwd" && exec timeout -s KILL 60 "$S" "$@")
    else
        (cd "$T/cwd" && exec "$S" "$@")
    fi
}

# row PATTERN ARG...: one malformed invocation.
row() {
    pat=$1; shift
    before=$(snapshot)
    run "$@" >"$W/out" 2>"$W/err" </dev/null
    st=$?
    after=$(snapshot)
    why=
    if [ "$st" -ge 128 ]; then why="crashed or hung (status $st)"
    elif [ "$st" != 2 ]; then why="status $st, not 2"
    elif [ -s "$W/out" ]; then why="output on stdout: $(head -c 120 "$W/out")"
    elif ! grep -Eq -- "$pat" "$W/err"; then
        why="stderr does not match /$(printf '%s' "$pat" | cut -c1-80)/: $(head -c 300 "$W/err" | cut -c1-200)"
    elif [ "$before" != "$after" ]; then
        why="files changed: $(printf '%s\n' "$before" >"$W/b";
            printf '%s\n' "$after" | diff "$W/b" - | head -5 | tr '\n' ' ')"
    fi
    if [ -z "$why" ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: stickslip $(printf '%s' "$*" | cut -c1-160)"
        echo "      $why"
    fi
}

# ---- inputs made at test time -------------------------------------------
printf 'kappa_p = 50\nnot a line\n' >"$T/badline.par"
printf 'k = nan\n' >"$T/nan.par"
printf 'W = 1e309\n' >"$T/overflow.par"
printf '# gains\nnosuch = 1\n' >"$T/unknown.par"
printf 'S_f = 0.02   # below C_f\n' >"$T/impossible.par"
printf 'k = 5\000garbage\n' >"$T/nul.par"
head -c 65536 "$S" >"$T/binary.par"            # the start of an ELF file
LC_ALL=C awk 'BEGIN { for (i = 0; i < 4000; i++)  # no NUL, no newline
    printf "%c", 128 + i % 128 }' >"$T/highbytes.par"
LC_ALL=C awk 'BEGIN { for (i = 0; i < 600; i++) printf "k"; print " = 1" }' \
    >"$T/longline.par"
yes '# a parameter file padded to 10 MB with comments' |
    head -c 10485760 >"$T/huge.par"
: >"$T/plain.txt"
mkdir "$T/dir" "$T/ro"
mkfifo "$T/fifo.par" 2>/dev/null || : >"$T/fifo.par"
long=$(LC_ALL=C awk 'BEGIN { for (i = 0; i < 5000; i++) printf "a" }')
G="-s J_T=500 -s kappa_p=50 -s kappa_i=750"
# a table of `continue`, as a resumed run would be given
"$S" continue $G --param beta_v --from 0 --to 300 --max-points 5 \
    >"$T/branch.tsv" 2>/dev/null
"$S" simulate --t-end 1 >"$T/sim.tsv" 2>/dev/null

# ---- unknown commands, options and names ---------------------------------
row "unknown command 'nosuchcommand'"        nosuchcommand
row "unknown command ''"                     ''
row "unknown or ambiguous option '--bogus'"  simulate --bogus
row "unknown or ambiguous option '--bogus'"  eig --bogus=3
row "unknown option -x"                      simulate -x
row "unknown option -x"                      eig -xs k=1
row "option '--json' takes no argument"      simulate --json=1
row "option '--t-end' needs an argument"     simulate --t-end
row "option -s needs an argument"            eig -s
row "option '--params' needs an argument"    orbit --params
row "unexpected argument 'extra'"            simulate extra
row "unknown parameter 'nosuch'"             simulate -s nosuch=1
row "unknown parameter 'j_t'"                eig -s j_t=1
row "unknown parameter ''"                   eig -s =5
row "'' is not of the form NAME=VALUE"       eig -s ''
row "'k' is not of the form NAME=VALUE"      eig -s k
row "assignment 'k=1aaaa.* is too long"      eig -s "k=1$long"
row "--param 'nosuch': unknown parameter"    continue --param nosuch --from 0 --to 1
row "--rule 'sometimes'"                     simulate --rule sometimes
row "--model 'magic'"                        orbit --model magic
row "--branch 'loop'"                        continue --param beta_v --from 0 --to 1 --branch loop

# ---- bad numbers ---------------------------------------------------------
row "parameter k = 'abc' is not a number"    eig -s k=abc
row "parameter k = '' is not a number"       eig -s k=
row "parameter k = '5abc' is not a number"   eig -s k=5abc
row "parameter k = '1,5' is not a number"    eig -s k=1,5
row "parameter W = '1e309' is out of range"  simulate -s W=1e309
row "parameter W = '-1e309' is out of range" eig -s W=-1e309
row "parameter k = nan is not finite"        simulate -s k=nan
row "parameter k = -?inf is not finite"      eig -s k=-inf
row "--ic '1,2,3'"                           simulate --ic 1,2,3
row "--ic '1,2,3,x'"                         simulate --ic 1,2,3,x
row "--ic '1,2,3,nan'"                       poincare --ic 1,2,3,nan
row "--ic '1e309,0,0,0'"                     simulate --ic 1e309,0,0,0
row "--ic '1,,3,4'"                          simulate --ic 1,,3,4
row "--ic '1,2,3,4,'"                        simulate --ic 1,2,3,4,
row "--ic ''"                                simulate --ic ''
row "--t-end '-1'"                           simulate --t-end -1
row "--t-end 'nan'"                          simulate --t-end nan
row "--t-end '1e309'"                        simulate --t-end 1e309
row "--dt-out '0'"                           simulate --dt-out 0
row "--dt-out ''"                            simulate --dt-out ''
row "--t-end/--dt-out: .* too many"          simulate --t-end 30 --dt-out 1e-300
row "--returns '0'"                          poincare --returns 0
row "--returns '2.5'"                        poincare --returns 2.5
row "--multiple '65'"                        orbit --multiple 65
row "--skip '-1'"                            orbit --skip -1
row "--guess '1,2'"                          orbit --guess 1,2
row "--max-points '0'"                       continue --param beta_v --from 0 --to 1 --max-points 0
row "--from '1e309'"                         continue --param beta_v --from 1e309 --to 1
row "--to 'inf'"                             continue --param beta_v --from 0 --to inf

# ---- impossible physics --------------------------------------------------
row "S_f = 0.01 must exceed kinetic friction C_f = 0.041" simulate -s S_f=0.01
row "S_f = 0.041 must exceed"                eig -s S_f=0.041
row "S_f = 0.05 must exceed kinetic friction C_f = 0.06" eig -s C_f=0.06 -s S_f=0.05
row "J_B = -446 must be positive"            simulate -s J_B=-446
row "J_T = 0 must be positive"               orbit -s J_T=0
row "k = -315 must be positive"              eig -s k=-315
row "W = 0 must be positive"                 poincare -s W=0
row "C_f = 0 must be positive"               eig -s C_f=0
row "beta_v = -1 must not be negative"       simulate -s beta_v=-1
row "kappa_p = -750 must not be negative"    eig -s kappa_p=-750
row "Omega_0 = -13 must not be negative"     eig -s Omega_0=-13
row "beta_v = -5 must not be negative"       continue $G --param beta_v --from -5 --to 10
row "J_B = -1 must be positive"              continue $G --param J_B --from 446 --to -1 -s J_B=-1

# ---- parameter files -----------------------------------------------------
row "--params $T/missing.par: cannot open"   eig --params "$T/missing.par"
row "--params : cannot open"                 eig --params ''
row "--params $T/dir: is a directory"        eig --params "$T/dir"
row "--params $T/fifo.par: not a regular file" eig --params "$T/fifo.par"
row "--params /dev/zero: not a regular file" eig --params /dev/zero
row "--params $T/huge.par: 10485760 bytes is too large" eig --params "$T/huge.par"
row "--params $T/binary.par:1: binary data"  simulate --params "$T/binary.par"
row "--params $T/nul.par:1: binary data"     eig --params "$T/nul.par"
row "$T/highbytes.par:1: "                   eig --params "$T/highbytes.par"
row "$T/longline.par:1: line too long"       eig --params "$T/longline.par"
row "$T/badline.par:2: expected NAME = VALUE" eig --params "$T/badline.par"
row "$T/nan.par:1: parameter k = nan is not finite" eig --params "$T/nan.par"
# (the library quotes the value untrimmed: "W = ' 1e309<newline>' is ...")
row "$T/overflow.par:1: parameter W = ' ?1e309" eig --params "$T/overflow.par"
row "$T/unknown.par:2: unknown parameter 'nosuch'" eig --params "$T/unknown.par"
row "S_f = 0.02 must exceed"                 orbit --params "$T/impossible.par"

# ---- outputs: nothing written, no temporary left, before any computation -
row "-o $T/nodir/out.tsv: cannot create a file there" simulate -o "$T/nodir/out.tsv"
row "-o $T/plain.txt/out.tsv: cannot create a file there: '$T/plain.txt' is not a directory" eig -o "$T/plain.txt/out.tsv"
row "-o $T/nodir/out.tsv: cannot create a file there: the directory '$T/nodir' does not exist" eig -o "$T/nodir/out.tsv"
row "-o $T/dir: is a directory"              orbit -o "$T/dir"
row "-o /proc/stickslip-out.tsv: cannot create a file there" orbit -o /proc/stickslip-out.tsv
row "-o /sys/stickslip-out.tsv: cannot create a file there" continue $G --param beta_v --from 0 --to 300 -o /sys/stickslip-out.tsv
row "-o /proc/version/out.tsv: cannot create" simulate --t-end 1e4 -o /proc/version/out.tsv
row "-o: empty file name"                    eig -o ''
row "-o given twice"                         eig -o "$T/a.tsv" -o "$T/b.tsv"
row "file name too long"                     eig -o "$T/$long"
if [ "$(id -u)" != 0 ]; then  # root writes into a read-only directory
    chmod 555 "$T/ro"
    row "-o $T/ro/out.tsv: cannot create a file there: Permission denied" simulate -o "$T/ro/out.tsv"
else
    skip=$((skip + 1))
fi

# ---- conflicting options, continuation and --resume ----------------------
row "--from and --to must differ"            continue --param beta_v --from 1 --to 1
row "--param, --from and --to are required"  continue --param beta_v --from 0
row "need --model smooth"                    continue $G --param beta_v --from 0 --to 1 --branch equilibrium
row "need --model smooth"                    continue $G --param beta_v --from 0 --to 1 --start hopf
row "--resume $T/branch.tsv with --json"     continue $G --param beta_v --from 0 --to 300 --resume "$T/branch.tsv" --json
row "--resume $T/missing.tsv: cannot open"   continue $G --param beta_v --from 0 --to 300 --resume "$T/missing.tsv"
row "--resume: empty file name"              continue $G --param beta_v --from 0 --to 300 --resume ''
row "--resume $T/sim.tsv: not a table of .stickslip continue" continue $G --param beta_v --from 0 --to 300 --resume "$T/sim.tsv"
row "--resume $T/binary.par:1: (binary data|not a row)|--resume $T/binary.par: not a table" continue $G --param beta_v --from 0 --to 300 --resume "$T/binary.par"
row "--resume $T/branch.tsv: continues 'beta_v', not --param J_B" continue $G --param J_B --from 446 --to 300 --resume "$T/branch.tsv"
row "--resume $T/branch.tsv: its branch starts at beta_v = 0, not at --from 1" continue $G --param beta_v --from 1 --to 300 --resume "$T/branch.tsv"
row "--resume $T/branch.tsv: its first point is not a cycle of these parameters" continue $G -s k=400 --param beta_v --from 0 --to 300 --resume "$T/branch.tsv"
row "--resume $T/dir: cannot read"           continue $G --param beta_v --from 0 --to 300 --resume "$T/dir"

# Input details (issue 24.11): hexadecimal refused, a parameter file's
# name given twice refused with both lines, the closed form's rates beyond
# what it represents refused by name (J_B = 1e-300 was SS_ELAPACK); a
# curve whose start row lies outside its box (issue 24.10) refused.
printf 'k = 900\nJ_B = 400\nk = 800\n' >"$T/dup.par"
row "W = '0x10' is hexadecimal"              eig -s W=0x10
row "W = '-0X1p3' is hexadecimal"            eig -s W=-0X1p3
row "--from '0x10'"                          continue --param J_B --from 0x10 --to 1
row "dup.par:3: k is set again \(first at line 1\)" eig --params "$T/dup.par"
row "the rate sqrt\(k / J_B\) = 1.77482e\+151 1/s exceeds 1e30" eig -s J_B=1e-300
row "the rate beta_v / J_B = .* exceeds 1e30" simulate -s beta_v=1e300
row "the start's row W = 100000 .* lies outside --y W:5000:50000" curve fold --x Omega_0:2:40 --y W:5e3:5e4 --model smooth

echo "bad_inputs: $pass passed, $fail failed${skip:+ ($skip skipped: run as root)}" |
    sed 's/ (0 skipped: run as root)//'
[ "$fail" = 0 ]
