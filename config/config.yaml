# Default study: a reduced synthetic sample so that `snakemake --cores 2` finishes in
# minutes. workflow/profiles/paper uses config/paper.yaml with the paper's counts.
seed: 20190401

specimens:
  use: synthetic          # synthetic, real or both
  sheet: config/specimens.tsv
  synthetic:
    individuals: 1        # per synthetic genus (the paper: 10); 2 or more for a stronger diet test
    faces: 60000
    roughness:            # scan-like texture along the normals (mm); amplitude 0 turns it off
      amplitude: 0.011
      correlation_length: 0.12

prepare:
  analysis_faces: 10000   # every specimen is cleaned and decimated to this many faces
  # Raw scans above this many faces: fast-simplification first, then MeshLab's quadric (10x
  # quicker at 2M faces, but the metrics move by more than 1 %: docs/performance.md). null:
  # MeshLab's quadric alone, as the paper.
  staged_above_faces: null
  # Every specimen cut by a plane first, one side kept (molaR's plyPlaneCut; dnekit prep cut),
  # to take crowns off below a common height; left out: no cut.
  # cut: {plane: "z=0.5", keep: above}

distance: geodesic
plugins: []               # modules registering metrics or experiments of one's own (docs)
orient: cervix            # RFI and OPCR on the crown turned by its cervical margin (or none)
bandwidths: [0.02, 0.04, 0.06, 0.08, 0.10, 0.12]

experiments:
  triangle_count:
    levels: [20000, 16000, 12000, 8000, 4000, 2000]
    bandwidths: [0.04, 0.06, 0.08, 0.10]
  remeshing:
    method: correspondence  # the paper's: donors' triangles carried onto each tooth
    donors: panel           # panel (fixed, see config/README.md) or all (every other specimen)
    panel: []               # donor ids; empty: the first specimen of each genus
    panel_size: 5           # the first specimen of each of the first 5 genera
    replicates: 3           # isotropic and poisson only
    bandwidths: [0.04, 0.06, 0.08]   # the paper also 0.10 (config/paper.yaml); here for time
  noise:
    replicates: 4         # the paper: 100
    amplitude: 0.003
    frame: unit_area
    bandwidths: [0.04, 0.06, 0.08]   # the paper also 0.10
  smoothing:
    bandwidth: 0.08
    protocols:
      # Avizo's "Smooth Surface" is proprietary: its stand-in was chosen on real teeth
      # (docs/paper.md, "Avizo stand-in"); an approximation.
      avizo_standin: {method: taubin, iterations: 100, step: 0.6, mu: -0.605}
      hc_laplacian: {method: hc_laplacian, iterations: 3}
      implicit_fairing: {method: implicit_fairing, iterations: 3}   # as MorphoTester
  smoothing_series:        # one specimen, from the raw mesh each time (the Avizo stand-in)
    method: taubin
    step: 0.6
    mu: -0.605
    iterations: [20, 40, 60, 80, 100, 120, 140, 160, 180, 200]
    bandwidth: 0.08
  boundary:                # faces touching the boundary, for the first specimens
    specimens: 2
    bandwidth: 0.08
  sin_surface:
    points: 2000
    surfaces: 20          # the paper: 100
    noisy_copies: 20      # the paper: 100
    amplitude: 0.001
    bandwidths: [0.08]
    constructions: [literal, trimmed]   # the paper's Delaunay mesh, and one without hull slivers
  eps_profile:              # ariaDNE of every specimen over a grid of bandwidths, one pass
    bandwidths: [0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.20]
  remeshing_quality:       # the re-meshing's transfers with folds injected (docs/paper.md)
    genera: 2               # the first specimen of each of the first 2 genera (null: of every one)
    maps: [stretch, harmonic]
    fold_levels: [0, 0.001, 0.003, 0.01, 0.03]   # the share of each donor's faces folded
    bandwidths: [0.08]
  protocols:               # every specimen as given, prepared by each published protocol
    names: [shan2019, morphotester_1.1.1, devries2024, morley_berthaume2023]
    reference: shan2019     # each compared with this one (dnekit prep protocol --list)
    bandwidths: [0.08]

# Beyond the paper: model selection over eps and diet inference (docs/diet.md).
diet_inference:
  components: 3             # principal components of the eps-profile kept (models b, c)
  bootstrap: 100            # bootstrap samples over specimens for the choice of eps
  choose_by: bic            # the criterion whose eps model (a) uses: aic, bic or loo_accuracy
  validation: leave_one_out # or leave_one_genus_out: no genus predicted from itself

# Beyond the paper: the diet comparison with the phylogeny (docs/phylogeny.md): PGLS, Pagel's
# lambda, Blomberg's K and the phylogenetic ANOVA over genus means, on the seven genera cut
# from the 10kTrees consensus tree (config/trees/README.md).
phylogeny:
  tree: config/trees/platyrrhini_10ktrees_genera.nwk
  taxon: genus
  names:                    # the synthetic genera stand for their living namesakes
    synthetic_alouatta: Alouatta
    synthetic_ateles: Ateles
    synthetic_brachyteles: Brachyteles
    synthetic_callicebus: Callicebus
    synthetic_chiropotes: Chiropotes
    synthetic_pithecia: Pithecia
    synthetic_saimiri: Saimiri
  permutations: 1000
