# compare.awk -v br=NAME -v mlo=P AUTO.tsv ROWS: stickslip's rows
# (rows.awk) against AUTO's (ss.auto's auto.tsv) on branch NAME.
#   hopf: the parameter and the period 2 pi / omega to 1e-8 relative
#   fold: as many as AUTO's, in order; the parameter to 1e-8, the period
#         to 1e-7 relative
#   pt:   the selected points (sel[] = 1, from the file of targets) matched
#         to AUTO's uz rows of the same piece at the same parameter; the
#         period and max theta_dot to 1e-7 relative, the largest non-trivial
#         multiplier's modulus to 1e-6 relative plus half a unit of AUTO's
#         sixth digit (it prints six) where AUTO's are reliable: parameter
#         >= mlo, and not within 1e-3 of 1 (near a fold AUTO's two
#         multipliers next to 1 are not told apart).
# Prints the worst of each and the failures; exit status 1 on a failure.
function abs(x) { return x < 0 ? -x : x }
function rel(x, y) { return abs(y) > 0 ? abs(x - y) / abs(y) : abs(x - y) }
function worst(key, r, where) { if (r > w[key]) { w[key] = r; wat[key] = where } }
function fail(msg) { print "auto.sh: FAIL: " br ": " msg; bad = 1 }
BEGIN { FS = "\t" }
FILENAME == ARGV[1] && /^#/ { next }
FILENAME == ARGV[1] && $1 == br {
    if ($2 == "hopf") { ah = $4; aht = $5 }
    else if ($2 == "fold") { nf++; afp[nf] = $4; aft[nf] = $5 }
    else { nu[$3]++; up[$3, nu[$3]] = $4; ut[$3, nu[$3]] = $5; um[$3, nu[$3]] = $6
           umu[$3, nu[$3]] = $7
           if ($3 > maxpiece || !seenp) { maxpiece = $3; seenp = 1 } }
    next }
FILENAME == ARGV[1] { next }
FILENAME == ARGV[2] { sel[$1] = 1; next }
$2 == "hopf" && !sh { sh = 1
    r = rel($4, ah); worst("hopf", r, $4)
    if (ah == "" || r > 1e-8) fail(sprintf("Hopf point %.17g, AUTO %s", $4, ah))
    r = rel($5, aht); worst("hopf_T", r, $4)
    if (r > 1e-8) fail(sprintf("Hopf period %.17g, AUTO %s", $5, aht))
    next }
$2 == "fold" { k++
    if (k > nf) { fail(sprintf("fold %d at %.17g: AUTO has %d", k, $4, nf)); next }
    r = rel($4, afp[k]); worst("fold", r, $4)
    if (r > 1e-8) fail(sprintf("fold %d at %.17g, AUTO %s (%.1e)", k, $4, afp[k], r))
    r = rel($5, aft[k]); worst("fold_T", r, $4)
    if (r > 1e-7) fail(sprintf("fold %d period %.17g, AUTO %s (%.1e)", k, $5, aft[k], r))
    next }
$2 == "pt" && ($4 in sel) && !(($3, $4) in done) { done[$3, $4] = 1
    n_sel++
    j = 0
    for (i = 1; i <= nu[$3]; i++)
        if (abs(up[$3, i] - $4) <= 1e-9 * (abs($4) > 1 ? abs($4) : 1)) { j = i; break }
    if (!j) { miss++; if (miss <= 5) missed = missed sprintf(" %.10g(piece %d)", $4, $3); next }
    matched++
    r = rel($5, ut[$3, j]); worst("period", r, $4)
    if (r > 1e-7) fail(sprintf("period at %.17g (piece %d): %.17g, AUTO %s (%.1e)", $4, $3, $5, ut[$3, j], r))
    r = rel($6, um[$3, j]); worst("max_theta_dot", r, $4)
    if (r > 1e-7) fail(sprintf("max theta_dot at %.17g (piece %d): %.17g, AUTO %s (%.1e)", $4, $3, $6, um[$3, j], r))
    m = umu[$3, j]
    if (m != "-" && $4 + 0 >= mlo && abs(m - 1) > 1e-3) {
        nm++
        e = m; for (u = 1; u * 10 <= abs(e); u *= 10) ; for (; u > abs(e); u /= 10) ;
        tol = 1e-6 * abs(m) + 5e-6 * u
        r = rel($7, m); worst("multiplier", r, $4 " (" $7 " against " m ")")
        if (abs($7 - m) > tol) fail(sprintf("max |multiplier| at %.17g (piece %d): %.17g, AUTO %s", $4, $3, $7, m))
    }
    next }
END {
    # partial: stickslip's branch stopped short (SS_AUTO_ALLOW_PARTIAL)
    if (k != nf && !partial) fail(sprintf("%d folds, AUTO %d", k, nf))
    if (matched < 50) fail(sprintf("%d points compared (of %d asked), 50 or more are needed", matched, n_sel))
    if (miss > 0.1 * n_sel) fail(sprintf("%d of %d points not found on AUTO's branch:%s", miss, n_sel, missed))
    printf "auto.sh: %s: %d points compared (%d missed by AUTO's steps), %d multipliers, %d folds\n", br, matched, miss, nm, k
    split("hopf hopf_T fold fold_T period max_theta_dot multiplier", key, " ")
    for (i = 1; i <= 7; i++) if (key[i] in w)
        printf "auto.sh: %s: worst relative difference, %s: %.2e at %s\n", br, key[i], w[key[i]], wat[key[i]]
    exit bad
}
