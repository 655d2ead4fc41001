#!/bin/sh
# tests/bench/map_throughput.sh CLI: grid throughput of `stickslip map`
# (points per second) for both models, on one core and on all cores; the
# median of 3 runs of a 20 x 20 (Omega_0, W) grid (10 x 10 for the smooth
# model), kappa_p = 50, kappa_i = 750.
S=${1:-build/stickslip}
all=$(nproc)
median3() { sort -g | sed -n 2p; }
run() { # model n threads -> seconds
    for i in 1 2 3; do
        s=$(date +%s.%N)
        OMP_NUM_THREADS=$3 "$S" map --model "$1" --x "Omega_0:2:20:$2" \
            --y "W:2e4:2e5:$2" -s kappa_p=50 -s kappa_i=750 >/dev/null || exit 1
        e=$(date +%s.%N)
        awk -v a="$s" -v b="$e" 'BEGIN { printf "%.6f\n", b - a }'
    done | median3
}
printf '#model\tpoints\tthreads\tseconds\tpoints_per_second\n'
for m in piecewise smooth; do
    n=20; [ "$m" = smooth ] && n=10
    for th in 1 "$all"; do
        t=$(run "$m" "$n" "$th")
        printf '%s\t%d\t%d\t%s\t%.1f\n' "$m" $((n * n)) "$th" "$t" \
            "$(awk -v n="$n" -v t="$t" 'BEGIN { print n * n / t }')"
    done
done
