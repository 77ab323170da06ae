# The paper's study plus the re-meshing quality sweep and the protocols at full size:
# snakemake --workflow-profile workflow/profiles/contrast --cores N
configfile: [config/paper.yaml, config/contrast.yaml]
rerun-incomplete: true
