$schema: "https://json-schema.org/draft/2020-12/schema"
description: settings of the ariaDNE robustness study (config/README.md)
type: object
required: [seed, specimens, prepare, distance, bandwidths, experiments, diet_inference]
properties:
  orient: {type: string, enum: [none, cervix], default: cervix}
  plugins:
    type: array
    description: Python modules imported first, which register metrics or experiments of one's own
    items: {type: string}
    default: []
  diet_inference:
    type: object
    required: [components, bootstrap, choose_by, validation]
    properties:
      components: {type: integer, minimum: 1}
      bootstrap: {type: integer, minimum: 0}
      choose_by: {type: string, enum: [aic, bic, loo_accuracy]}
      validation: {type: string, enum: [leave_one_out, leave_one_genus_out]}
  phylogeny:
    type: object
    description: >-
      the diet comparison with a tree (results/phylo_diet.csv, results/phylo_signal.csv;
      docs/phylogeny.md); left out, the study makes none
    required: [tree]
    additionalProperties: false
    properties:
      tree: {type: string, description: a Newick or Nexus file with branch lengths}
      taxon:
        type: string
        enum: [genus]
        default: genus
        description: >-
          the sample sheet's column whose values are the tree's tips or their genera (the
          sheet has no species column; `dnekit compare --taxon` takes any column of a table)
      names:
        type: object
        description: the sheet's taxa renamed to the tree's (a sheet's label -> a tip or a genus)
        additionalProperties: {type: string}
        default: {}
      permutations:
        type: integer
        minimum: 0
        maximum: 100000
        default: 1000
        description: shuffles for Blomberg's K and Brownian simulations for the phylogenetic ANOVA
  seed: {type: integer}
  specimens:
    type: object
    required: [use, sheet, synthetic]
    properties:
      use: {type: string, enum: [synthetic, real, both]}
      sheet: {type: string}
      on_problem:
        type: string
        enum: [stop, exclude]
        default: stop
        description: >-
          what a specimen the study cannot use does (every mesh of the sheet is read before
          any job): stop the study with every problem of every specimen, or leave those
          specimens out and list them (results/excluded_specimens.csv, summary.md)
      synthetic:
        type: object
        required: [individuals, faces]
        properties:
          individuals: {type: integer, minimum: 1}
          faces: {type: integer, minimum: 20000}
          roughness:
            type: object
            required: [amplitude, correlation_length]
            properties:
              amplitude: {type: number, minimum: 0}
              correlation_length: {type: number, exclusiveMinimum: 0}
  prepare:
    type: object
    required: [analysis_faces]
    properties:
      analysis_faces: {type: integer, minimum: 500}
      repair:
        type: boolean
        default: false
        description: >-
          repair every specimen's mesh first as `dnekit prep repair` does (flipped, duplicate
          and degenerate faces, non-manifold edges and vertices); the changes are recorded in
          results/specimen_checks.csv
      cut:
        type: [object, "null"]
        description: >-
          every specimen cut by a plane before anything else, as molaR's plyPlaneCut cuts
          (faces crossing the plane split at it; `dnekit prep cut`): plane "z=H" (or x=, y=,
          or "A,B,C,D"), keep above (default) or below; left out or null: no cut
        required: [plane]
        additionalProperties: false
        properties:
          plane: {type: string}
          keep: {type: string, enum: [above, below], default: above}
      protocol:
        type: [string, "null"]
        default: null
        description: >-
          a registered preparation protocol (dnekit prep protocol --list) applied to every
          specimen's mesh as given, in place of the cleaning and the decimation to
          analysis_faces; null: those
      staged_above_faces:
        type: [integer, "null"]
        minimum: 1000
        description: >-
          specimens with more faces than this are decimated by fast-simplification to 8 times
          analysis_faces first, then MeshLab's quadric (dnekit prep decimate --method staged);
          null: MeshLab's quadric alone for every specimen
  distance: {type: string, enum: [geodesic, euclidean]}
  paper_values:
    type: string
    description: the paper's published values, printed beside ours in summary.md
    default: config/paper_values.yaml
  bandwidths: &bandwidths
    type: array
    minItems: 1
    items: {type: number, exclusiveMinimum: 0}
  experiments:
    type: object
    required: [triangle_count, remeshing, noise, smoothing, smoothing_series, boundary,
               sin_surface, eps_profile]
    properties:
      triangle_count:
        type: object
        required: [levels, bandwidths]
        properties:
          levels: {type: array, minItems: 2, items: {type: integer, minimum: 100}}
          bandwidths: *bandwidths
      remeshing:
        type: object
        required: [replicates, method, bandwidths]
        properties:
          replicates: {type: integer, minimum: 2}
          method: {type: string, enum: [correspondence, isotropic, poisson]}
          donors: {type: string, enum: [panel, all], default: panel}
          panel: {type: array, items: {type: string}, default: []}
          panel_size: {type: integer, minimum: 1, default: 7}
          bandwidths: *bandwidths
      noise:
        type: object
        required: [replicates, amplitude, frame, bandwidths]
        properties:
          replicates: {type: integer, minimum: 2}
          amplitude: {type: number, minimum: 0}
          frame: {type: string, enum: [unit_area, raw]}
          bandwidths: *bandwidths
      smoothing:
        type: object
        required: [bandwidth, protocols]
        properties:
          bandwidth: {type: number, exclusiveMinimum: 0}
          protocols:
            type: object
            minProperties: 1
            additionalProperties:
              type: object
              required: [method, iterations]
              properties:
                method: &smoothing_method
                  type: string
                  enum: [hc_laplacian, laplacian, laplacian_free_boundary, cotangent_laplacian,
                         taubin, implicit_fairing, implicit_fairing_normalized]
                iterations: {type: integer, minimum: 0}
                step: &step {type: number, exclusiveMinimum: 0}
                mu: &mu {type: number, exclusiveMaximum: 0}
      smoothing_series:
        type: object
        required: [method, iterations, bandwidth]
        properties:
          method: *smoothing_method
          step: *step
          mu: *mu
          iterations: {type: array, minItems: 1, items: {type: integer, minimum: 1}}
          bandwidth: {type: number, exclusiveMinimum: 0}
      boundary:
        type: object
        required: [specimens, bandwidth]
        properties:
          specimens: {type: integer, minimum: 1}
          bandwidth: {type: number, exclusiveMinimum: 0}
      sin_surface:
        type: object
        required: [points, surfaces, noisy_copies, amplitude, bandwidths, constructions]
        properties:
          points: {type: integer, minimum: 3}
          surfaces: {type: integer, minimum: 2}
          noisy_copies: {type: integer, minimum: 2}
          amplitude: {type: number, minimum: 0}
          bandwidths: *bandwidths
          constructions:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, enum: [literal, trimmed]}
      eps_profile:
        type: object
        required: [bandwidths]
        properties:
          bandwidths: {type: array, minItems: 2, items: {type: number, exclusiveMinimum: 0}}
      protocols:
        type: object
        description: >-
          every specimen's mesh as given, prepared by each of these registered protocols (dnekit
          prep protocol --list) and measured with every metric; each compared with the reference
        default:
          run: true
          names: [shan2019, morphotester_1.1.1, devries2024, morley_berthaume2023]
          reference: shan2019
          bandwidths: [0.08]
        required: [names, reference, bandwidths]
        properties:
          run: {type: boolean, default: true}
          names: {type: array, minItems: 2, uniqueItems: true, items: {type: string}}
          reference: {type: string}
          bandwidths: *bandwidths
      remeshing_quality:
        type: object
        description: >-
          the re-meshing's transfers degraded step by step: each disk map, each fraction of
          the donor's triangles folded before they land, on the first specimens
        default:
          run: true
          genera: 2
          maps: [stretch, harmonic]
          fold_levels: [0, 0.001, 0.003, 0.01, 0.03]
          bandwidths: [0.08]
        required: [genera, maps, fold_levels, bandwidths]
        properties:
          run: {type: boolean, default: true}
          genera: {type: [integer, "null"], minimum: 1}
          maps:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, enum: [stretch, harmonic]}
          fold_levels:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: number, minimum: 0, maximum: 0.5}
          bandwidths: *bandwidths
