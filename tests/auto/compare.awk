# compare.awk -v br=NAME AUTO.tsv AUTO_CHECK.tsv TARGETS ROWS: stickslip's
# rows (rows.awk) against AUTO-07p's (ss.auto's auto.tsv, at the finer
# NTST) on branch NAME; AUTO_CHECK.tsv is AUTO's run at the coarser NTST,
# which says where AUTO's multipliers are reliable.
#   hopf: the parameter and the period 2 pi / omega to 1e-8 relative
#   fold: as many as AUTO's, in order; the parameter to 1e-8, the period
#         to 1e-7 relative
#   pt:   the rows whose parameter is in TARGETS matched to AUTO's uz rows
#         of the same piece (folds passed) at the same parameter; period
#         and max theta_dot to 1e-7 relative; the largest non-trivial
#         multiplier's modulus to 1e-6 relative, plus half a unit of
#         AUTO's sixth digit (it prints six), where AUTO's is reliable:
#         its two runs print it alike (within 1e-6 relative plus a unit of
#         the sixth digit, the two roundings), and it is not within 1e-3
#         of 1 (next to a fold a second multiplier nears the trivial one,
#         and which of the two is "trivial", the one nearest 1, is within
#         either side's error).
# A point's value outside its tolerance is not a failure yet when -v
# disp=FILE is given: it is written to FILE as a dispute (branch, quantity,
# parameter, piece, stickslip's value, AUTO's, the relative tolerance), and
# auto.sh has a third method decide it (tests/auto/shoot.sh: the cycle by
# shooting, rk8pd at 1e-13): stickslip must be within the same tolerance of
# that.  Hopf points, folds and counts are never disputed.
# Prints the counts and the worst of each; exit status 1 on a failure.
function abs(x) { return x < 0 ? -x : x }
function rel(x, y) { return abs(y) > 0 ? abs(x - y) / abs(y) : abs(x - y) }
function unit6(x,   u) { x = abs(x); if (x == 0) return 0
    for (u = 1; u * 10 <= x; u *= 10) ; for (; u > x; u /= 10) ; return 1e-5 * u }
function worst(key, r, where) { if (!(key in w) || r > w[key]) { w[key] = r; wat[key] = where } }
function fail(msg) { print "auto.sh: FAIL: " br ": " msg; bad = 1 }
function dispute(q, p, pc, v, a, tol, msg) {
    if (disp == "") { fail(msg); return }
    printf "%s\t%s\t%s\t%d\t%.17g\t%s\t%g\n", br, q, p, pc, v, a, tol >>disp; ndisp++ }
function near(a, b) { return abs(a - b) <= 1e-9 * (abs(b) > 1 ? abs(b) : 1) }
BEGIN { FS = "\t" }
FNR == 1 { f++ }
/^#/ { next }
f == 1 && $1 == br {
    if ($2 == "hopf") { ah = $4; aht = $5 }
    else if ($2 == "fold") { nf++; afp[nf] = $4; aft[nf] = $5 }
    else { nu[$3]++; up[$3, nu[$3]] = $4; ut[$3, nu[$3]] = $5; um[$3, nu[$3]] = $6
           umu[$3, nu[$3]] = $7 }
    next }
f == 2 && $1 == br && $2 != "hopf" && $2 != "fold" {
    nc[$3]++; cp[$3, nc[$3]] = $4; cm[$3, nc[$3]] = $7; next }
f <= 2 { next }
f == 3 { sel[$1] = 1; next }
$2 == "hopf" && !sh { sh = 1
    r = rel($4, ah); worst("hopf", r, $4)
    if (ah == "" || r > 1e-8) fail(sprintf("Hopf point %.17g, AUTO %s", $4, ah))
    r = rel($5, aht); worst("hopf_period", r, $4)
    if (r > 1e-8) fail(sprintf("Hopf period %.17g, AUTO %s", $5, aht))
    next }
$2 == "fold" { k++
    if (k > nf) { fail(sprintf("fold %d at %.17g: AUTO has %d", k, $4, nf)); next }
    if (afp[k] == "-") { fail(sprintf("fold %d at %.17g: AUTO's did not converge", k, $4)); next }
    r = rel($4, afp[k]); worst("fold", r, $4)
    if (r > 1e-8) fail(sprintf("fold %d at %.17g, AUTO %s (%.1e)", k, $4, afp[k], r))
    r = rel($5, aft[k]); worst("fold_period", r, $4)
    if (r > 1e-7) fail(sprintf("fold %d period %.17g, AUTO %s (%.1e)", k, $5, aft[k], r))
    next }
$2 == "pt" && ($4 in sel) && !(($3, $4) in done) { done[$3, $4] = 1
    n_sel++
    j = 0
    for (i = 1; i <= nu[$3]; i++) if (near(up[$3, i], $4)) { j = i; break }
    if (!j) { miss++; if (miss <= 5) missed = missed sprintf(" %.10g(piece %d)", $4, $3); next }
    matched++
    r = rel($5, ut[$3, j]); worst("period", r, $4)
    if (r > 1e-7) dispute("period", $4, $3, $5, ut[$3, j], 1e-7, sprintf("period at %.17g (piece %d): %.17g, AUTO %s (%.1e)", $4, $3, $5, ut[$3, j], r))
    r = rel($6, um[$3, j]); worst("max_theta_dot", r, $4)
    if (r > 1e-7) dispute("max_theta_dot", $4, $3, $6, um[$3, j], 1e-7, sprintf("max theta_dot at %.17g (piece %d): %.17g, AUTO %s (%.1e)", $4, $3, $6, um[$3, j], r))
    m = umu[$3, j]
    if (m == "-" || m == "inf") { nodata++; next }
    if (abs(m - 1) <= 1e-3) { atone++; next }
    c = ""
    for (i = 1; i <= nc[$3]; i++) if (near(cp[$3, i], $4)) { c = cm[$3, i]; break }
    if (c == "" || c == "-" || abs(c - m) > 1e-6 * abs(m) + unit6(m) + unit6(c)) {
        unrel++; r = c == "" || c == "-" ? -1 : rel(c, m)
        if (r > wu) { wu = r; wuat = $4 " (" c " against " m ")" }
        next }
    nm++
    tol = 1e-6 * abs(m) + 0.5 * unit6(m)
    r = rel($7, m); worst("multiplier", r, $4 " (" $7 " against " m ")")
    # the same, stickslip's value rounded to AUTO's six digits
    r = rel(sprintf("%.6g", $7), m); worst("multiplier_6_digits", r, $4 " (" $7 " against " m ")")
    if (abs($7 - m) > tol) dispute("max_abs_multiplier", $4, $3, $7, m, 1e-6, sprintf("max |multiplier| at %.17g (piece %d): %.17g, AUTO %s", $4, $3, $7, m))
    next }
END {
    if (k != nf) fail(sprintf("%d folds, AUTO %d", k, nf))
    if (matched < 50) fail(sprintf("%d points compared (of %d asked), 50 or more are needed", matched, n_sel))
    if (miss > 0.1 * n_sel) fail(sprintf("%d of %d points not found on AUTO's branch:%s", miss, n_sel, missed))
    if (nm < 25) fail(sprintf("%d multipliers compared, 25 or more are needed", nm))
    if (ndisp) printf "auto.sh: %s: %d values outside the tolerance of AUTO's, for the third method to decide\n", br, ndisp
    if (miss) printf "auto.sh: %s: not on AUTO's branch:%s\n", br, missed
    printf "auto.sh: %s: %d points compared (%d not on AUTO's branch), %d folds, %d multipliers (not compared: %d where AUTO's two runs disagree%s; %d within 1e-3 of 1; %d without)\n", \
        br, matched, miss, k, nm, unrel, unrel ? sprintf(", by up to %.1e at %s", wu, wuat) : "", atone, nodata
    split("hopf hopf_period fold fold_period period max_theta_dot multiplier multiplier_6_digits", key, " ")
    for (i = 1; i <= 8; i++) if (key[i] in w)
        if (w[key[i]] > 0)
            printf "auto.sh: %s: worst relative difference, %s: %.2e at %s\n", br, key[i], w[key[i]], wat[key[i]]
        else
            printf "auto.sh: %s: worst relative difference, %s: 0 (alike everywhere)\n", br, key[i]
    exit bad
}
