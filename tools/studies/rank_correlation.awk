# Ranks and Spearman's rank correlation for the variant studies (variant_study.sh,
# vo_variant_study.sh), prepended to each study's own awk program.
# rank(x, r, n): r[i] = the rank of x[i] among x[1..n], 1 = smallest, ties averaged.
function rank(x, r, n,   i, j, less, eq) {
  for (i = 1; i <= n; i++) {
    less = 0; eq = 0
    for (j = 1; j <= n; j++) { if (x[j] < x[i]) less++; else if (x[j] == x[i]) eq++ }
    r[i] = less + (eq + 1) / 2
  }
}
# spearman(ra, rb, n): the Pearson correlation of two rank vectors (0 when one is constant).
function spearman(ra, rb, n,   i, ma, mb, sab, saa, sbb) {
  ma = 0; mb = 0
  for (i = 1; i <= n; i++) { ma += ra[i]; mb += rb[i] }
  ma /= n; mb /= n
  sab = 0; saa = 0; sbb = 0
  for (i = 1; i <= n; i++) { sab += (ra[i] - ma) * (rb[i] - mb); saa += (ra[i] - ma) ^ 2; sbb += (rb[i] - mb) ^ 2 }
  return (saa > 0 && sbb > 0) ? sab / sqrt(saa * sbb) : 0
}
