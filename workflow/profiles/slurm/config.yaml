# The paper's study on a SLURM cluster (pip install snakemake-executor-plugin-slurm; the
# docs/clusters.md):
#   snakemake --workflow-profile workflow/profiles/slurm --default-resources slurm_account=<account>
# Tested on a real one-node Slurm 22.05 cluster by tests/cluster/test_slurm.py.
executor: slurm
# Jobs handed to SLURM at once: the paper profile has about 570, so most queue at once.
# With job arrays (--slurm-array-jobs, below) it must exceed the jobs of any array rule:
# the executor waits until all of a rule's jobs have arrived.
jobs: 500
configfile: config/paper.yaml
# No account here (a placeholder is rejected or charged): give yours as above or in your
# own profile; where the cluster has no accounts, add --slurm-no-account. Without either
# the executor guesses the account of your latest job (sacct), or goes on without one.
default-resources:
  mem_mb: 2000
  runtime: 30
# Per job of the paper profile (70 specimens of 10,000 faces, geodesic), measured on one
# specimen (docs/clusters.md): triangle count 48 s, re-meshing 5.6 s a donor
# (69 donors: about 6.6 min), noise 4.6 s a copy (100: about 7.7 min), smoothing 14 s,
# eps-profile 10 s, diet 7 s; at most 214 MB a job. Limits are at least 4x the time.
set-resources:
  repair: {mem_mb: 2000, runtime: 10}          # prepare.repair only
  prepare: {mem_mb: 2000, runtime: 10}
  triangle_count: {mem_mb: 2000, runtime: 10}
  remeshing: {mem_mb: 2000, runtime: 30}       # 69 donors x (transfer + ariaDNE)
  noise: {mem_mb: 2000, runtime: 30}           # 100 noisy copies
  smoothing: {mem_mb: 1000, runtime: 5}
  smoothing_series: {mem_mb: 1000, runtime: 10}
  boundary_energy: {mem_mb: 1000, runtime: 5}
  diet: {mem_mb: 1000, runtime: 5}
  eps_profile: {mem_mb: 1000, runtime: 5}
  view: {mem_mb: 1000, runtime: 5}
  sin_surfaces: {mem_mb: 2000, runtime: 120}   # 100 surfaces x 101 meshes of 2,000 points
  diet_inference: {mem_mb: 2000, runtime: 30}
# How the executor learns that jobs ended. With accounting (slurmdbd) the default, sacct,
# is right. Without it sacct cannot answer: give `--slurm-status-command squeue`, which sees
# a job only until the cluster's MinJobAge (default 300 s) after it ends, so the first
# check must come well before that (the executor wants MinJobAge >= 3 x this delay).
slurm-init-seconds-before-status-checks: 20
rerun-incomplete: true
# A job killed by the cluster (node failure, preemption) is submitted once more; a job
# that fails on its input fails again, with its log.
retries: 1
# After a node failure the executor reports the job (NODE_FAIL) and resubmits it once,
# excluding the failed node. SLURM's own requeue (JobRequeue=1, its default) would rerun the
# same job as well, after the executor had given up on it (tested: it then ran beside the
# resubmission and after the workflow had ended); the executor alone decides.
slurm-no-requeue: true
# Output files on a shared file system appear on the submitting host with a delay.
latency-wait: 60
# No job arrays: on the CI study they did not cut the overhead (308 s against 288 s without,
# benchmarks/bench_slurm.py), which is each job's own Snakemake start, not sbatch. Where a
# cluster limits submissions, add e.g. --slurm-array-jobs prepare,smoothing,diet,eps_profile,view
# The aggregations take seconds: they run in the submitting Snakemake (Snakefile's
# localrules), not as jobs.
