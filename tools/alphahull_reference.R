# One case of molaR 6.0's alpha-hull footprint (issue 46, item 1), run by
# tools/alphahull_reference.py in its own R process (interp's triangulation can crash R):
#
#   Rscript tools/alphahull_reference.R mesh FILE.ply OUT_PREFIX
#   Rscript tools/alphahull_reference.R points POINTS.tsv OUT_PREFIX   (x, y columns)
#
# Writes OUT_PREFIX.arcs.tsv (alphahull 2.5's ahull() arcs at molaR's default alpha 0.075:
# c1, c2, r, v.x, v.y, theta, end1, end2, in ahull's order) and OUT_PREFIX.result.tsv
# (what molaR does: its stop and why, or RFI and its 2D area; findA's alpha). For a mesh the
# points are molaR's own: RFI() run up to its ahull() call (its code, cut there); for a
# point set, the points as given.
args <- commandArgs(trailingOnly = TRUE)
kind <- args[1]
source_file <- args[2]
prefix <- args[3]
suppressMessages({
  library(alphahull)
  library(Rvcg)
  library(molaR)
})
num <- function(x) formatC(x, digits = 17, format = "g")
alpha <- 0.075
stop_reason <- function(arcs) {
  if (length(arcs[, 7]) != length(unique(arcs[, 7]))) return("repeated end1")
  if (length(which(arcs[, "end1"] - arcs[, "end2"] == 0)) > 0) return("zero-length arc")
  ""
}
if (kind == "mesh") {
  mesh <- vcgPlyRead(source_file)
  # molaR's RFI up to its hull: its own body, returning the hull and its points there
  body_text <- deparse(molaR::RFI)
  at <- grep("hull <- ahull(pancake2[, 1:2], alpha = alpha)", body_text, fixed = TRUE)
  stopifnot(length(at) == 1)
  body_text <- append(body_text, "return(list(hull = hull, points = pancake2))", after = at)
  upto <- eval(parse(text = body_text))
  environment(upto) <- asNamespace("molaR")
  got <- suppressWarnings(upto(mesh))
  hull <- got$hull
  points <- got$points[, 1:2]
  rfi <- tryCatch({
    invisible(capture.output(r <- suppressWarnings(molaR::RFI(mesh))))
    c(r$Surface_RFI, r$Two_D_Area, r$Alpha_Warning)
  }, error = function(e) conditionMessage(e))
  found <- tryCatch(suppressWarnings(molaR:::findA(cbind(points, 0), alpha)),
                    error = function(e) conditionMessage(e))
} else {
  points <- as.matrix(read.table(source_file, header = TRUE, sep = "\t"))
  hull <- ahull(points, alpha = alpha)
  rfi <- "a point set: no RFI"
  found <- tryCatch(suppressWarnings(molaR:::findA(cbind(points, 0), alpha)),
                    error = function(e) conditionMessage(e))
}
arcs <- hull$arcs
write.table(data.frame(c1 = num(arcs[, 1]), c2 = num(arcs[, 2]), r = num(arcs[, 3]),
                       v.x = num(arcs[, 4]), v.y = num(arcs[, 5]), theta = num(arcs[, 6]),
                       end1 = arcs[, 7], end2 = arcs[, 8]),
            paste0(prefix, ".arcs.tsv"), sep = "\t", quote = FALSE, row.names = FALSE)
result <- data.frame(
  what = c("n_points", "n_arcs", "n_xahull", "stop", "rfi", "area_2d", "alpha_warning",
           "find_alpha"),
  value = c(nrow(points), nrow(arcs), nrow(hull$xahull), stop_reason(arcs),
            if (is.character(rfi)) rfi else num(rfi[1]),
            if (is.character(rfi)) "" else num(rfi[2]),
            if (is.character(rfi)) "" else as.character(as.logical(rfi[3])),
            if (is.character(found)) found else num(found))
)
write.table(result, paste0(prefix, ".result.tsv"), sep = "\t", quote = FALSE, row.names = FALSE)
