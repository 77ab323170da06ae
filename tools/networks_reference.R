# Reference values of doolkit's poly.network(), dkborder() and dkcrop() and molaR's
# OPCbinareas() and plyPlaneCut(), made with the released programs (doolkit 1.42.2, molaR
# 6.0, Rvcg 0.25, Morpho 2.13) for tests/test_networks.py and tests/test_cuts.py.
#
#   Rscript tools/networks_reference.R MESH_FOLDER OUT_FOLDER MESH...
#
# with R_LIBS holding those packages (../shared/reference/r-packages/README.md) and a large
# C stack (`ulimit -s unlimited`: molaR's OPC finds patches by recursion). Writes
# OUT_FOLDER/{poly_network,dkborder,dkcrop,opcbinareas,plane_cut}.tsv and versions.txt.
# Numbers are written with 17 significant digits.

args <- commandArgs(trailingOnly = TRUE)
folder <- args[1]
out <- args[2]
meshes <- args[-(1:2)]
dir.create(out, showWarnings = FALSE, recursive = TRUE)
suppressMessages({
  library(Rvcg)
  library(doolkit)
  library(molaR)
})
options(expressions = 500000)
# SECTIONS (an environment variable) names the parts to make again, all by default.
sections <- strsplit(Sys.getenv("SECTIONS", "networks,crops,molar,figures,oedist,nonmanifold"),
                     ",")[[1]]
num <- function(x) formatC(x, digits = 17, format = "g")
read_doolkit <- function(file) vcgImport(file, updateNormals = TRUE, clean = TRUE, silent = TRUE)

# poly.network: per mesh, face value and bin, the patches and their areas -------------------
if ("networks" %in% sections) {
rows <- list()
value_of <- list(
  slope = function(m) doolkit::slope(m),
  orientation = function(m) doolkit::orient(m),
  elevation = function(m) doolkit::elev(m)
)
bins_of <- list(slope = c(0, 90, 4), orientation = c(0, 360, 8), elevation = c(NA, NA, 4))
for (name in meshes) {
  m <- read_doolkit(file.path(folder, name))
  areas <- vcgArea(m, perface = TRUE)$pertriangle
  for (by in names(value_of)) {
    y <- value_of[[by]](m)
    span <- bins_of[[by]]
    low <- if (is.na(span[1])) min(y) else span[1]
    high <- if (is.na(span[2])) max(y) else span[2]
    n <- span[3]
    edges <- low + (high - low) * (0:n) / n
    edges[n + 1] <- high
    for (min_size in c(3, 10)) {
      for (k in 1:n) {
        net <- poly.network(m, y, lwr.limit = edges[k], upr.limit = edges[k + 1],
                            min.size = min_size)
        # membership follows faces in poly.network's result
        patches <- split(net@faces, net@membership)
        sizes <- sort(vapply(patches, length, 1L), decreasing = TRUE)
        patch_areas <- vapply(patches, function(f) sum(areas[f]), 1.0)
        rows[[length(rows) + 1]] <- data.frame(
          mesh = name, by = by, min_size = min_size, bin = k,
          lower = num(edges[k]), upper = num(edges[k + 1]),
          n_patches = length(patches),
          sizes = paste(sizes, collapse = " "),
          area = num(sum(patch_areas))
        )
      }
    }
  }
}
write.table(do.call(rbind, rows), file.path(out, "poly_network.tsv"), sep = "\t",
            quote = FALSE, row.names = FALSE)
}

# dkborder and dkcrop -------------------------------------------------------------------------
if ("crops" %in% sections) {
border <- list()
crop <- list()
for (name in meshes) {
  m <- read_doolkit(file.path(folder, name))
  b <- dkborder(m)
  border[[length(border) + 1]] <- data.frame(
    mesh = name, n_listed = length(b), faces = paste(sort(unique(b)), collapse = " ")
  )
  y <- doolkit::elev(m)
  for (side in c("above", "below")) {
    chosen <- if (side == "above") which(y > median(y)) else which(y <= median(y))
    cropped <- dkcrop(m, chosen)
    crop[[length(crop) + 1]] <- data.frame(
      mesh = name, selection = paste("elevation", side, "median"),
      threshold = num(median(y)), n_vertices = ncol(cropped$vb), n_faces = ncol(cropped$it),
      area = num(vcgArea(cropped)),
      z_sum = num(sum(cropped$vb[3, ]))
    )
  }
}
write.table(do.call(rbind, border), file.path(out, "dkborder.tsv"), sep = "\t",
            quote = FALSE, row.names = FALSE)
write.table(do.call(rbind, crop), file.path(out, "dkcrop.tsv"), sep = "\t",
            quote = FALSE, row.names = FALSE)
}

# molaR: OPCbinareas (its bar plot's heights) and plyPlaneCut ----------------------------------
binareas <- function(opc_result) {
  f <- molaR::OPCbinareas
  captured <- NULL
  env <- new.env(parent = environment(f))
  assign("barplot", function(height, ...) captured <<- height, envir = env)
  environment(f) <- env
  f(opc_result)
  captured
}
clip_source <- deparse(molaR:::meshClip)
broken <- grep("allNorms <- cbind(plyFile$normals, newNormals)", clip_source, fixed = TRUE)
stopifnot(length(broken) == 1)
clip_source[broken] <-
  "allNorms <- cbind(plyFile$normals[1:3, , drop = FALSE], cl$normals[1:3, , drop = FALSE])"
clip <- eval(parse(text = clip_source))
environment(clip) <- asNamespace("molaR")
bin_rows <- list()
cut_rows <- list()
for (name in if ("molar" %in% sections) meshes else character()) {
  m <- vcgPlyRead(file.path(folder, name))
  for (case in list(c(0, 3, 0), c(0, 5, 0), c(10, 3, 0), c(0, 3, 0.5), c(10, 3, 0.5))) {
    result <- suppressWarnings(capture.output(
      o <- molaR::OPC(m, rotation = case[1], minimum_faces = case[2], minimum_area = case[3])
    ))
    heights <- binareas(o)
    bins <- if (length(names(heights))) names(heights) else rep("", length(heights))
    bin_rows[[length(bin_rows) + 1]] <- data.frame(
      mesh = name, rotation = case[1], minimum_faces = case[2], minimum_area = case[3],
      bin = bins, area = num(as.numeric(heights))
    )
  }
  # plyPlaneCut fails in molaR 6.0 on every mesh (its meshClip binds the mesh's four-row
  # normals to the new vertices' normals transposed); its cut is molaR's own meshClip with
  # that one line corrected, on the plane plyPlaneCut makes of `axis`, `cut_value` and
  # `flipAxis`.
  z <- m$vb[3, ]
  planes <- list()
  for (q in c(0.25, 0.5, 0.9)) {
    height <- as.numeric(quantile(z, q))
    planes[[length(planes) + 1]] <- c(0, 0, 1, -height)  # z >= height
    planes[[length(planes) + 1]] <- c(0, 0, -1, height)  # flipAxis: z <= height
  }
  # a plane through a vertex, and an oblique one
  planes[[length(planes) + 1]] <- c(0, 0, 1, -z[order(z)[length(z) %/% 2]])
  planes[[length(planes) + 1]] <- c(0.3, -0.2, 1, -as.numeric(quantile(z, 0.6)))
  for (plane in planes) {
    cut <- tryCatch(suppressWarnings(clip(m, plane[1], plane[2], plane[3], plane[4])),
                    error = function(e) conditionMessage(e))
    if (is.character(cut)) {  # molaR fails on this cut: say so
      cut_rows[[length(cut_rows) + 1]] <- data.frame(
        mesh = name, a = num(plane[1]), b = num(plane[2]), c = num(plane[3]),
        d = num(plane[4]), side = paste("error:", gsub("\\s+", " ", cut)),
        n_vertices = NA, n_faces = NA, area = NA, x_sum = NA, z_sum = NA
      )
      next
    }
    for (side in c("meshA", "meshB")) {
      s <- cut[[side]]
      cut_rows[[length(cut_rows) + 1]] <- data.frame(
        mesh = name, a = num(plane[1]), b = num(plane[2]), c = num(plane[3]),
        d = num(plane[4]), side = side,
        n_vertices = if (is.null(s)) 0 else ncol(s$vb),
        n_faces = if (is.null(s)) 0 else ncol(s$it),
        area = if (is.null(s)) num(0) else num(vcgArea(s)),
        x_sum = if (is.null(s)) num(0) else num(sum(s$vb[1, ])),
        z_sum = if (is.null(s)) num(0) else num(sum(s$vb[3, ]))
      )
    }
  }
}
if ("molar" %in% sections) {
  write.table(do.call(rbind, bin_rows), file.path(out, "opcbinareas.tsv"), sep = "\t",
              quote = FALSE, row.names = FALSE)
  write.table(do.call(rbind, cut_rows), file.path(out, "plane_cut.tsv"), sep = "\t",
              quote = FALSE, row.names = FALSE)
}

# molaR's figures: the numbers DNEDensities, DNEpie and Check2D draw -------------------------
densities <- function(dne_result, type) {
  f <- molaR::DNEDensities
  captured <- list()
  env <- new.env(parent = environment(f))
  assign("dev.new", function(...) invisible(NULL), envir = env)
  assign("plot", function(x, ...) invisible(NULL), envir = env)
  assign("legend", function(...) invisible(NULL), envir = env)
  assign("polygon", function(x, ...) captured[[length(captured) + 1]] <<- x, envir = env)
  environment(f) <- env
  f(dne_result, type = type)
  names(captured) <- c("convex", "concave")
  captured
}
figure_rows <- list()
for (name in if ("figures" %in% sections) meshes else character()) {
  m <- vcgPlyRead(file.path(folder, name))
  invisible(capture.output(d <- molaR::DNE(m)))
  figure_rows[[length(figure_rows) + 1]] <- data.frame(
    mesh = name, figure = "DNEpie", part = c("convex", "concave"), what = "area",
    n = NA, value = num(c(d$Convex_Area, d$Concave_Area)), at = NA
  )
  figure_rows[[length(figure_rows) + 1]] <- data.frame(
    mesh = name, figure = "DNEbar", part = c("convex", "concave"), what = "dne",
    n = NA, value = num(c(d$Convex_DNE, d$Concave_DNE)), at = NA
  )
  for (type in c("DNE", "area")) {
    for (part in c("convex", "concave")) {
      k <- densities(d, type)[[part]]
      at <- c(1, 100, 256, 400, 512)
      figure_rows[[length(figure_rows) + 1]] <- data.frame(
        mesh = name, figure = paste0("DNEDensities_", type), part = part,
        what = c("bw", "from", "to", paste0("y", at)), n = k$n,
        value = num(c(k$bw, k$x[1], k$x[length(k$x)], k$y[at])), at = c(NA, NA, NA, at)
      )
    }
  }
  # molaR's RFI crashes R (a segmentation fault in interp's triangulation under ahull) on
  # doolkit's model surfaces, whose vertices lie on a grid: their footprint is not drawn.
  rfi <- if (startsWith(name, "doolkit_")) NULL else tryCatch({
    invisible(capture.output(r <- suppressWarnings(molaR::RFI(m))))
    r
  }, error = function(e) NULL)
  if (!is.null(rfi)) {
    tris <- rfi$Footprint_Triangles
    figure_rows[[length(figure_rows) + 1]] <- data.frame(
      mesh = name, figure = "Check2D", part = "footprint", what = c("triangles", "area"),
      n = nrow(tris), value = num(c(nrow(tris), rfi$Two_D_Area)), at = NA
    )
  }
}
if ("figures" %in% sections) {
  write.table(do.call(rbind, figure_rows), file.path(out, "molar_figures.tsv"), sep = "\t",
              quote = FALSE, row.names = FALSE)
}

# oedist: doolkit's enamel thickness of its Pongo pair (closest point and along rays) ----------
pair <- c(oes = "doolkit_Pongo_pygmaeus_SMF-1117_EM_50k.ply",
          edj = "doolkit_Pongo_pygmaeus_SMF-1117_DE_50k.ply")
if ("oedist" %in% sections && all(file.exists(file.path(folder, pair)))) {
  oes <- read_doolkit(file.path(folder, pair[["oes"]]))
  edj <- read_doolkit(file.path(folder, pair[["edj"]]))
  thick <- list()
  faces <- list()
  for (ray in c(FALSE, TRUE)) {
    d <- doolkit::oedist(oes, edj, ray = ray)
    thick[[length(thick) + 1]] <- data.frame(
      oes = pair[["oes"]], edj = pair[["edj"]], ray = ray, n_faces = length(d),
      mean = num(mean(d)), median = num(median(d)), max = num(max(d)),
      weighted = num(sum(d * vcgArea(oes, perface = TRUE)$pertriangle))
    )
    every <- seq(1, length(d), by = 50)
    faces[[length(faces) + 1]] <- data.frame(ray = ray, face = every, oedist = num(d[every]))
  }
  # Rvcg's rays themselves (meshDist's ray = TRUE), every 10th OES vertex: whether a ray
  # met the EDJ within Morpho's raytol (50) and the signed distance taken
  rays <- vcgRaySearch(oes, edj, mintol = 0, maxtol = 50, mindist = TRUE)
  every <- seq(1, ncol(oes$vb), by = 10)
  write.table(data.frame(vertex = every, hit = rays$quality[every],
                         distance = num(rays$distance[every])),
              file.path(out, "oedist_ray_vertices.tsv"), sep = "\t", quote = FALSE,
              row.names = FALSE)
  write.table(do.call(rbind, thick), file.path(out, "oedist.tsv"), sep = "\t",
              quote = FALSE, row.names = FALSE)
  write.table(do.call(rbind, faces), file.path(out, "oedist_faces.tsv"), sep = "\t",
              quote = FALSE, row.names = FALSE)
}

# doolkit on non-manifold surfaces (tools/nonmanifold_cases.py): its pairing of faces ----------
if ("nonmanifold" %in% sections) {
  nm_rows <- list()
  for (name in c("nonmanifold_fin.ply", "nonmanifold_cross.ply", "nonmanifold_book.ply")) {
    m <- read_doolkit(file.path(folder, name))
    add <- function(what, value) {
      nm_rows[[length(nm_rows) + 1]] <<- data.frame(mesh = name, what = what, value = num(value))
    }
    add("n_faces", ncol(m$it))
    add("area", vcgArea(m))
    o <- doolkit::opc(m)
    add("opc", o$opc)
    for (k in 1:8) add(paste0("opc_bin", k), o$patches$Count[k])
    add("opc_bins4_rotation_-45", doolkit::opc(m, bins = 4, rotation = -45)$opc)
    add("opcr", doolkit::opcr(m)$opcr)
    y <- doolkit::orient(m)
    for (k in 1:4) {
      net <- poly.network(m, y, lwr.limit = 90 * (k - 1), upr.limit = 90 * k)
      add(paste0("poly_network_orientation_", k, "_patches"), length(unique(net@membership)))
      add(paste0("poly_network_orientation_", k, "_faces"), length(net@faces))
    }
  }
  write.table(do.call(rbind, nm_rows), file.path(out, "nonmanifold.tsv"), sep = "\t",
              quote = FALSE, row.names = FALSE)
}

versions <- sapply(c("doolkit", "molaR", "Rvcg", "Morpho", "igraph", "rgl"),
                   function(p) as.character(packageVersion(p)))
writeLines(c(R.version.string, paste(names(versions), versions)),
           file.path(out, "versions.txt"))
