#!/bin/sh
# tests/map.sh: `stickslip map` and `merge`: a small grid computed in four
# shards by GNU parallel on this machine, merged, must equal the unsharded
# run byte for byte; so must a run on one thread; merge refuses parts that
# do not fit together.  Usage: sh tests/map.sh build/stickslip
SS=${1:-build/stickslip}
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
T=$(mktemp -d) || exit 1
trap 'rm -rf "$T"' EXIT
GRID="--x beta_v:0:150:7 --y kappa_i:500:1000:3 -s kappa_p=50 --bistable"

"$SS" map $GRID -o "$T/full.tsv" && ok || bad "unsharded run"
OMP_NUM_THREADS=1 "$SS" map $GRID -o "$T/serial.tsv" && ok || bad "serial run"
cmp -s "$T/full.tsv" "$T/serial.tsv" && ok || bad "threads change the output"
[ "$(grep -vc '^#' "$T/full.tsv")" = 21 ] && ok || bad "21 rows expected"
grep -q 'slip-stick' "$T/full.tsv" && grep -q 'steady' "$T/full.tsv" \
    && ok || bad "both slip-stick and steady in the grid"

if command -v parallel >/dev/null 2>&1; then
    parallel --will-cite "$SS" map $GRID --shard {}/4 -o "$T/part{}.tsv" \
        ::: 0 1 2 3 && ok || bad "parallel shards"
    "$SS" merge "$T/part2.tsv" "$T/part0.tsv" "$T/part3.tsv" "$T/part1.tsv" \
        -o "$T/merged.tsv" && ok || bad "merge"
    cmp -s "$T/full.tsv" "$T/merged.tsv" && ok \
        || bad "merged differs from unsharded"
    "$SS" merge "$T/part0.tsv" "$T/part1.tsv" "$T/part2.tsv" \
        >/dev/null 2>"$T/err"
    [ $? = 2 ] && grep -q 'missing' "$T/err" && ok || bad "missing shard"
    "$SS" merge "$T/part0.tsv" "$T/part0.tsv" "$T/part1.tsv" "$T/part2.tsv" \
        "$T/part3.tsv" >/dev/null 2>&1
    [ $? = 2 ] && ok || bad "duplicate shard accepted"
    "$SS" map --x beta_v:0:150:7 --y kappa_i:500:1000:3 -s kappa_p=51 \
        --bistable --shard 3/4 -o "$T/other3.tsv" && ok || bad "other part"
    "$SS" merge "$T/part0.tsv" "$T/part1.tsv" "$T/part2.tsv" \
        "$T/other3.tsv" >/dev/null 2>"$T/err"
    [ $? = 2 ] && grep -q 'same map' "$T/err" && ok \
        || bad "part of another map accepted"
    head -n -1 "$T/part1.tsv" >"$T/trunc1.tsv"
    "$SS" merge "$T/part0.tsv" "$T/trunc1.tsv" "$T/part2.tsv" \
        "$T/part3.tsv" >/dev/null 2>&1
    [ $? = 2 ] && ok || bad "truncated part accepted"
else
    echo "map: GNU parallel is not installed (apt-get install parallel):" \
         "sharded tests skipped"
fi

"$SS" map --x beta_v:0:1:2 >/dev/null 2>&1; [ $? = 2 ] && ok || bad "no --y"
"$SS" map --x nope:0:1:2 --y W:1e4:2e4:2 >/dev/null 2>&1
[ $? = 2 ] && ok || bad "unknown parameter"
"$SS" map --x beta_v:0:1:2 --y W:-1:2e4:2 >/dev/null 2>&1
[ $? = 2 ] && ok || bad "invalid grid value"
"$SS" map --x beta_v:0:1:2 --y W:1e4:2e4:2 --shard 4/4 >/dev/null 2>&1
[ $? = 2 ] && ok || bad "bad shard"

echo "map: $pass passed, $fail failed"
[ "$fail" = 0 ]
