# The two experiments beyond the paper at full size: the re-meshing quality sweep on the
# first specimen of every genus with every other specimen a donor, and every specimen under
# every preparation protocol. Read after config/paper.yaml (workflow/profiles/contrast), so
# the paper's own jobs are those of the paper profile, and a finished paper study reruns none.
experiments:
  remeshing_quality:
    run: true
    genera: null
  protocols:
    run: true
