"""Clean a specimen and bring it to the analysis resolution (rule prepare), or prepare it by
a registered protocol (config prepare.protocol)."""

from dnekit import Mesh, clean_mesh, load_mesh, save_ply
from dnekit.prep import decimate, preparation_method
from dnekit.prep.protocols import apply_protocol
from dnekit.study.jobs import workflow_job

with workflow_job(snakemake, f"specimen {snakemake.wildcards.specimen}") as log:
    mesh = load_mesh(snakemake.input.mesh)
    cut = snakemake.params.cut
    if cut is not None:  # the crown cut off below a plane first (molaR's plyPlaneCut)
        from dnekit.prep.cutting import kept_side

        whole = mesh.n_faces
        mesh, _ = kept_side(mesh, cut["plane"], cut.get("keep", "above"))
        log.info("%s: cut at %s, %s kept: %d of %d faces", mesh.path, cut["plane"],
                 cut.get("keep", "above"), mesh.n_faces, whole)  # fmt: skip
    protocol = snakemake.params.protocol
    if protocol is not None:
        prepared, steps = apply_protocol(mesh, protocol)
        for line in steps:
            log.info("%s: protocol %s: %s", mesh.path, protocol, line)
    else:
        clean = clean_mesh(mesh, warn_components=False)
        # Back to the file's units: the experiments scale to unit area themselves.
        cleaned = Mesh(clean.vertices / clean.scale + clean.center, clean.faces, path=mesh.path)
        target = snakemake.params.analysis_faces
        method = preparation_method(cleaned.n_faces, snakemake.params.staged_above_faces)
        prepared = decimate(cleaned, target, method) if cleaned.n_faces > target else cleaned
        log.info(
            "%s: %d faces read, %d after cleaning, %d prepared (%s decimation)",
            mesh.path,
            mesh.n_faces,
            cleaned.n_faces,
            prepared.n_faces,
            method,
        )
    save_ply(snakemake.output.mesh, prepared)
    if hasattr(snakemake.output, "donor_map"):
        from dnekit.prep.correspondence import write_donor_map

        # From the mesh as the other jobs read it back.
        write_donor_map(snakemake.output.donor_map, load_mesh(snakemake.output.mesh))
