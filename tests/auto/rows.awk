# rows.awk -v br=NAME TABLE: stickslip continue's table as rows
#   br kind piece param period max_theta_dot max_abs_multiplier label
# kind fold|hopf|pt, piece = the folds passed; columns found by the
# header's names, so that added columns do not matter.
BEGIN { FS = "\t"; OFS = "\t" }
/^#/ { sub(/^#/, ""); for (i = 1; i <= NF; i++) c[$i] = i; next }
{ lab = $c["label"]; kind = lab == "fold" ? "fold" : lab == "hopf" ? "hopf" : "pt"
  # (the steady rotation's branch has max_real_eigenvalue in its place)
  m = ("max_abs_multiplier" in c) ? $c["max_abs_multiplier"] : $c["max_real_eigenvalue"]
  print br, kind, piece + 0, $1, $c["period"], $c["max_theta_dot"], m, lab
  if (kind == "fold") piece++ }
