# Reference values of the phylogenetic comparisons, by ape, nlme and phytools
# (run by tools/phylo_reference.py: Rscript tools/phylo_reference.R TREE.nex OUT_FOLDER).
#
# Writes, in OUT_FOLDER:
#   traits.tsv     case, taxon, group and the traits of every case
#   trees.tsv      case and its tree (Newick, as ape's keep.tip prunes the 10kTrees tree)
#   reference.tsv  case, trait, quantity, value (17 significant digits)
#   versions.txt   R's and the packages' versions
#
# Conventions: PGLS by nlme::gls with ape's corBrownian / corPagel and the tips' own
# variances as fixed weights (varFixed on the tree's diagonal: nlme's correlation structures
# are correlations, and the 10kTrees tips are not exactly equidistant), REML for the F tests;
# the PGLS lambda maximizes the ML likelihood over [0, 1]; Pagel's lambda and Blomberg's K
# by phytools::phylosig; the one-way ANOVA by lm; contrasts by ape::pic.

suppressMessages({
  library(ape)
  library(nlme)
  library(phytools)
})
args <- commandArgs(trailingOnly = TRUE)
out <- args[2]

read_10ktrees <- function(path) {
  # The website's file carries a web server's warning after END;: drop what follows it.
  lines <- readLines(path, warn = FALSE)
  end <- max(grep("END;", lines, fixed = TRUE))
  lines[end] <- sub("END;.*", "END;", lines[end])
  file <- tempfile(fileext = ".nex")
  writeLines(lines[1:end], file)
  read.nexus(file)
}

full <- read_10ktrees(args[1])
set.seed(20261224)

# Case "sim43": every 7th tip of the sorted labels (43 species), traits simulated on it.
tips43 <- sort(full$tip.label)[seq(1, length(full$tip.label), by = 7)]
sim43 <- keep.tip(full, tips43)
n <- Ntip(sim43)
groups43 <- c("a", "b", "c")[(seq_len(n) %% 3) + 1]
names(groups43) <- sim43$tip.label
V <- vcv(sim43)
lambda_vcv <- function(C, lambda) lambda * (C - diag(diag(C))) + diag(diag(C))
correlated <- function(C) as.vector(t(chol(C)) %*% rnorm(nrow(C)))
traits43 <- data.frame(
  brownian = correlated(V),
  lambda_half = correlated(lambda_vcv(V, 0.5)),
  white_noise = rnorm(n),
  row.names = sim43$tip.label
)
traits43$diet_shift <- correlated(V) + 12 * (groups43 == "b") - 6 * (groups43 == "c")

# Case "genera7": the default study's genera, each by its alphabetically first species.
genera <- c("Alouatta", "Ateles", "Brachyteles", "Callicebus", "Chiropotes", "Pithecia", "Saimiri")
first_species <- sapply(genera, function(g) sort(grep(paste0("^", g, "_"), full$tip.label, value = TRUE))[1])
genera7 <- keep.tip(full, first_species)
genera7$tip.label <- names(first_species)[match(genera7$tip.label, first_species)]
groups7 <- c(Alouatta = "folivore", Ateles = "frugivore", Brachyteles = "folivore",
             Callicebus = "frugivore", Chiropotes = "hard-object", Pithecia = "hard-object",
             Saimiri = "frugivore")[genera7$tip.label]
traits7 <- data.frame(brownian = correlated(vcv(genera7)), row.names = genera7$tip.label)
traits7$diet_shift <- correlated(vcv(genera7)) + 8 * (groups7 == "folivore")

# Case "real": the real teeth's DNE, RFI and OPCR (real_traits.tsv, measured by dnekit).
real <- read.delim(file.path(out, "real_traits.tsv"), stringsAsFactors = FALSE)
real_tips <- ifelse(real$taxon == "Callicebus",
                    sort(grep("^Callicebus_", full$tip.label, value = TRUE))[1], real$taxon)
real_tree <- keep.tip(full, real_tips)
real_tree$tip.label <- real$taxon[match(real_tree$tip.label, real_tips)]
traits_real <- data.frame(real[, c("dne", "rfi", "opcr")], row.names = real$taxon)
groups_real <- setNames(real$group, real$taxon)

rows <- list()
put <- function(case, trait, quantity, value) {
  rows[[length(rows) + 1]] <<- sprintf("%s\t%s\t%s\t%.17g", case, trait, quantity, value)
}

pgls_fit <- function(tree, y, g, lambda, method) {
  d <- data.frame(y = y, g = factor(g), sp = names(y), vf = diag(vcv(tree))[names(y)])
  structure <- if (is.null(lambda)) corBrownian(1, phy = tree, form = ~sp) else
    corPagel(lambda, phy = tree, form = ~sp, fixed = TRUE)
  gls(y ~ g, data = d, correlation = structure, weights = varFixed(~vf), method = method)
}

measure <- function(case, tree, traits, groups) {
  for (trait in names(traits)) {
    y <- setNames(traits[[trait]], rownames(traits))[tree$tip.label]
    g <- groups[tree$tip.label]
    a <- anova(lm(y ~ factor(g)))
    put(case, trait, "anova_f", a[1, 4]); put(case, trait, "anova_p", a[1, 5])
    bm <- anova(pgls_fit(tree, y, g, NULL, "REML"))
    put(case, trait, "pgls_bm_f", bm[2, 2]); put(case, trait, "pgls_bm_p", bm[2, 3])
    put(case, trait, "pgls_bm_logl_ml", logLik(pgls_fit(tree, y, g, NULL, "ML")))
    lam <- phylosig(tree, y, method = "lambda", test = TRUE)
    put(case, trait, "lambda", lam$lambda); put(case, trait, "lambda_logl", lam$logL)
    put(case, trait, "lambda_logl0", lam$logL0); put(case, trait, "lambda_p", lam$P)
    put(case, trait, "blomberg_k", phylosig(tree, y, method = "K"))
    likelihood <- function(l) as.numeric(logLik(pgls_fit(tree, y, g, l, "ML")))
    best <- optimize(likelihood, c(0, 1), maximum = TRUE, tol = 1e-10)
    ends <- c(likelihood(0), likelihood(1))
    at <- c(best$maximum, 0, 1)[which.max(c(best$objective, ends))]
    put(case, trait, "pgls_lambda", at)
    put(case, trait, "pgls_lambda_logl", max(best$objective, ends))
    f <- anova(pgls_fit(tree, y, g, at, "REML"))
    put(case, trait, "pgls_lambda_f", f[2, 2]); put(case, trait, "pgls_lambda_p", f[2, 3])
    if (is.binary(tree)) {
      contrasts <- pic(y, tree)
      for (k in seq_along(contrasts)) put(case, trait, paste0("pic_", k), contrasts[k])
    }
  }
  if (is.binary(tree) && ncol(traits) >= 2) {
    x <- setNames(traits[[1]], rownames(traits))[tree$tip.label]
    y <- setNames(traits[[2]], rownames(traits))[tree$tip.label]
    fit <- summary(lm(pic(y, tree) ~ pic(x, tree) - 1))$coefficients
    pair <- paste(names(traits)[2], names(traits)[1], sep = "~")
    put(case, pair, "pic_slope", fit[1, 1]); put(case, pair, "pic_t", fit[1, 3])
    put(case, pair, "pic_p", fit[1, 4])
  }
}

measure("sim43", sim43, traits43, groups43)
measure("genera7", genera7, traits7, groups7)
measure("real", real_tree, traits_real, groups_real)

# The pruned trees' covariances, against which dnekit's pruning is checked.
for (case in c("sim43", "genera7", "real")) {
  tree <- list(sim43 = sim43, genera7 = genera7, real = real_tree)[[case]]
  C <- vcv(tree)
  for (i in seq_len(nrow(C))) for (j in seq_len(i)) {
    put(case, paste(rownames(C)[i], colnames(C)[j], sep = "|"), "vcv", C[i, j])
  }
}
writeLines(c("case\ttrait\tquantity\tvalue", unlist(rows)), file.path(out, "reference.tsv"))

table_of <- function(case, traits, groups) {
  lines <- character()
  for (taxon in rownames(traits)) {
    values <- sprintf("%s=%.17g", names(traits), unlist(traits[taxon, ]))
    lines <- c(lines, paste(case, taxon, groups[[taxon]], paste(values, collapse = ";"), sep = "\t"))
  }
  lines
}
writeLines(c("case\ttaxon\tgroup\ttraits",
             table_of("sim43", traits43, groups43), table_of("genera7", traits7, groups7),
             table_of("real", traits_real, groups_real)), file.path(out, "traits.tsv"))
writeLines(c("case\tnewick", paste("sim43", write.tree(sim43), sep = "\t"),
             paste("genera7", write.tree(genera7), sep = "\t"),
             paste("real", write.tree(real_tree), sep = "\t")), file.path(out, "trees.tsv"))
writeLines(c(R.version.string,
             paste("ape", packageVersion("ape")), paste("nlme", packageVersion("nlme")),
             paste("phytools", packageVersion("phytools")),
             "made by tools/phylo_reference.py (tools/phylo_reference.R), seed 20261224"),
           file.path(out, "versions.txt"))
