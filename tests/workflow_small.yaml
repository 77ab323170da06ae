# A small study for the CI regression test (tests/test_workflow.py).
seed: 7
specimens:
  use: synthetic
  sheet: config/specimens.tsv
  synthetic:
    individuals: 1
    faces: 20000
    roughness: {amplitude: 0.011, correlation_length: 0.12}
prepare: {analysis_faces: 3000}
distance: euclidean
orient: cervix
bandwidths: [0.06, 0.08]
experiments:
  triangle_count: {levels: [8000, 4000, 2000], bandwidths: [0.08]}
  remeshing: {method: correspondence, donors: panel, panel: [], panel_size: 3, replicates: 2,
              bandwidths: [0.08]}
  noise: {replicates: 2, amplitude: 0.003, frame: unit_area, bandwidths: [0.08]}
  smoothing:
    bandwidth: 0.08
    protocols:
      avizo_standin: {method: taubin, iterations: 100, step: 0.6, mu: -0.605}
      hc_laplacian: {method: hc_laplacian, iterations: 3}
      implicit_fairing: {method: implicit_fairing, iterations: 3}
  smoothing_series: {method: taubin, step: 0.6, mu: -0.605, iterations: [20, 40], bandwidth: 0.08}
  boundary: {specimens: 1, bandwidth: 0.08}
  sin_surface: {points: 500, surfaces: 3, noisy_copies: 3, amplitude: 0.001, bandwidths: [0.08],
                constructions: [literal, trimmed]}
  eps_profile: {bandwidths: [0.04, 0.06, 0.08, 0.1, 0.12]}
  remeshing_quality: {genera: 1, maps: [stretch, harmonic], fold_levels: [0, 0.01, 0.03],
                      bandwidths: [0.08]}
  # Two protocols: the comparison's every path at the least cost (the suite builds this study
  # three times; Morley & Berthaume's measures the 20,000-face mesh as it is).
  protocols: {names: [shan2019, devries2024], reference: shan2019, bandwidths: [0.08]}
diet_inference: {components: 2, bootstrap: 20, choose_by: bic, validation: leave_one_out}
phylogeny:
  tree: config/trees/platyrrhini_10ktrees_genera.nwk
  taxon: genus
  names: {synthetic_alouatta: Alouatta, synthetic_ateles: Ateles,
          synthetic_brachyteles: Brachyteles, synthetic_callicebus: Callicebus,
          synthetic_chiropotes: Chiropotes, synthetic_pithecia: Pithecia,
          synthetic_saimiri: Saimiri}
  permutations: 200
