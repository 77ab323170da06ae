# The values published in the ariaDNE paper, printed beside ours in results/summary.md and
# used by results/claims.csv.
#
#   Shan S., Kovalsky S. Z., Winchester J. M., Boyer D. M. & Daubechies I. (2019). ariaDNE:
#   a robustly implemented algorithm for Dirichlet energy of the normal. Methods in Ecology
#   and Evolution 10(4), 541-552. doi:10.1111/2041-210X.13148
#
# Every number printed in the article's Tables 1-3, as printed (trailing zeros dropped by
# YAML), from tests/data/paper/shan2019_tables.tsv (tests/test_paper_values.py checks
# each cell against it). Row and column names are those of our tables
# (results/table1_robustness_cv.csv, table2_smoothing.csv, table3_tukey.csv); the schema is
# workflow/schemas/paper_values.schema.yaml. A cell of ours that the paper does not print
# is null, and `not_printed` says why.
source: "Shan et al. 2019, Methods in Ecology and Evolution 10:541-552, doi:10.1111/2041-210X.13148"
notes: "Table 3 p-values printed as 0.0000 (below 0.00005) are entered as 0. Table 2's COV cannot be recomputed from its printed ratios (Alouatta DNE 0.38, 0.35, 0.48 give a sample CV of 0.169; printed 0.120): it is the article's own figure. Table 2's Avizo column is 100 iterations of Avizo's Smooth Surface; ours is its stand-in (README)."

# Table 1: mean coefficient of variation (sd / mean) over the 70 molars.
table1:
  ariadne_0.04: {triangle_count_teeth: 0.0213, remeshing_teeth: 0.0824, noise_teeth: 0.0055, remeshing_sin_surface: null, noise_sin_surface: null, remeshing_sin_surface_trimmed: null, noise_sin_surface_trimmed: null}
  ariadne_0.06: {triangle_count_teeth: 0.0114, remeshing_teeth: 0.0429, noise_teeth: 0.0044, remeshing_sin_surface: null, noise_sin_surface: null, remeshing_sin_surface_trimmed: null, noise_sin_surface_trimmed: null}
  ariadne_0.08: {triangle_count_teeth: 0.0117, remeshing_teeth: 0.0304, noise_teeth: 0.0039, remeshing_sin_surface: null, noise_sin_surface: null, remeshing_sin_surface_trimmed: null, noise_sin_surface_trimmed: null}
  ariadne_0.1: {triangle_count_teeth: 0.0117, remeshing_teeth: 0.0293, noise_teeth: 0.0038, remeshing_sin_surface: null, noise_sin_surface: null, remeshing_sin_surface_trimmed: null, noise_sin_surface_trimmed: null}
  dne: {triangle_count_teeth: 0.420, remeshing_teeth: 2.3075, noise_teeth: 0.0169, remeshing_sin_surface: null, noise_sin_surface: null, remeshing_sin_surface_trimmed: null, noise_sin_surface_trimmed: null}

# Table 2: one molar per genus, smoothed value / raw value, and the COV over the three
# smoothed surfaces.
table2:
  "Alouatta dne": {avizo_standin_over_raw: 0.38, hc_laplacian_over_raw: 0.35, implicit_fairing_over_raw: 0.48, cov_smoothed: 0.120}
  "Alouatta ariadne_0.08": {avizo_standin_over_raw: 1.00, hc_laplacian_over_raw: 0.90, implicit_fairing_over_raw: 0.90, cov_smoothed: 0.049}
  "Ateles dne": {avizo_standin_over_raw: 0.57, hc_laplacian_over_raw: 0.46, implicit_fairing_over_raw: 0.57, cov_smoothed: 0.144}
  "Ateles ariadne_0.08": {avizo_standin_over_raw: 1.05, hc_laplacian_over_raw: 0.93, implicit_fairing_over_raw: 0.93, cov_smoothed: 0.056}
  "Brachyteles dne": {avizo_standin_over_raw: 0.54, hc_laplacian_over_raw: 0.45, implicit_fairing_over_raw: 0.57, cov_smoothed: 0.127}
  "Brachyteles ariadne_0.08": {avizo_standin_over_raw: 1.06, hc_laplacian_over_raw: 0.96, implicit_fairing_over_raw: 0.95, cov_smoothed: 0.053}
  "Callicebus dne": {avizo_standin_over_raw: 0.46, hc_laplacian_over_raw: 0.39, implicit_fairing_over_raw: 0.52, cov_smoothed: 0.122}
  "Callicebus ariadne_0.08": {avizo_standin_over_raw: 0.99, hc_laplacian_over_raw: 0.90, implicit_fairing_over_raw: 0.91, cov_smoothed: 0.074}
  "Chiropotes dne": {avizo_standin_over_raw: 0.51, hc_laplacian_over_raw: 0.37, implicit_fairing_over_raw: 0.48, cov_smoothed: 0.112}
  "Chiropotes ariadne_0.08": {avizo_standin_over_raw: 1.02, hc_laplacian_over_raw: 0.95, implicit_fairing_over_raw: 0.94, cov_smoothed: 0.06}
  "Pithecia dne": {avizo_standin_over_raw: 0.43, hc_laplacian_over_raw: 0.29, implicit_fairing_over_raw: 0.41, cov_smoothed: 0.165}
  "Pithecia ariadne_0.08": {avizo_standin_over_raw: 1.02, hc_laplacian_over_raw: 0.94, implicit_fairing_over_raw: 0.93, cov_smoothed: 0.058}
  "Saimiri dne": {avizo_standin_over_raw: 0.33, hc_laplacian_over_raw: 0.44, implicit_fairing_over_raw: 0.56, cov_smoothed: 0.169}
  "Saimiri ariadne_0.08": {avizo_standin_over_raw: 1.00, hc_laplacian_over_raw: 0.90, implicit_fairing_over_raw: 0.92, cov_smoothed: 0.056}

# Table 3: Tukey HSD p-values for the six diet pairs.
table3:
  Fo-Fr: {rfi: 0.0001, dne: 0.0224, ariadne_0.02: 0.0512, ariadne_0.04: 0.8362, ariadne_0.06: 0.0207, ariadne_0.08: 0.0002, ariadne_0.1: 0.0000, ariadne_0.12: 0.0000}
  Fo-H: {rfi: 0.0000, dne: 0.0000, ariadne_0.02: 0.0010, ariadne_0.04: 0.0003, ariadne_0.06: 0.0000, ariadne_0.08: 0.0000, ariadne_0.1: 0.0000, ariadne_0.12: 0.0000}
  Fo-I: {rfi: 0.2414, dne: 0.8463, ariadne_0.02: 0.8986, ariadne_0.04: 0.7564, ariadne_0.06: 0.6544, ariadne_0.08: 0.5584, ariadne_0.1: 0.5893, ariadne_0.12: 0.7376}
  Fr-H: {rfi: 0.9372, dne: 0.2295, ariadne_0.02: 0.5425, ariadne_0.04: 0.0049, ariadne_0.06: 0.0000, ariadne_0.08: 0.0000, ariadne_0.1: 0.0000, ariadne_0.12: 0.0000}
  Fr-I: {rfi: 0.1888, dne: 0.3910, ariadne_0.02: 0.4738, ariadne_0.04: 0.3461, ariadne_0.06: 0.0034, ariadne_0.08: 0.0000, ariadne_0.1: 0.0000, ariadne_0.12: 0.0000}
  H-I: {rfi: 0.0689, dne: 0.0125, ariadne_0.02: 0.0627, ariadne_0.04: 0.0002, ariadne_0.06: 0.0000, ariadne_0.08: 0.0000, ariadne_0.1: 0.0000, ariadne_0.12: 0.0000}

# Cells of ours that the paper does not print, and why.
not_printed:
  - cells: "table1: every *_sin_surface and *_sin_surface_trimmed column"
    reason: "the paper shows its sin-surface results as figures only (no numbers); the trimmed construction is ours"
  - cells: "table1: rows ariadne_0.02 and ariadne_0.12"
    reason: "Table 1 reports eps 0.04 to 0.10 only"
  - cells: "table2: the raw column"
    reason: "the paper prints the raw value as 1 (values are divided by it); ours is the value itself"

