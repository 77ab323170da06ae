"""Write tests/data/phylo/: the reference values of the phylogenetic comparisons
(tests/test_phylo.py), made by the R programs users compare with (ape, nlme, phytools).

Run once by hand, where R and Debian's r-cran-ape, r-cran-nlme and r-cran-phytools are
(`apt-get install r-base-core r-cran-ape r-cran-nlme r-cran-phytools`):

    ./run python tools/phylo_reference.py

It measures the real teeth of tests/data/meshes (DNE, RFI and OPCR, molaR's conventions,
crowns turned up by their cervix), writes them as a trait table of their species
(real_traits.tsv), then runs tools/phylo_reference.R, which prunes the 10kTrees consensus
tree, simulates traits on it (seeded) and writes every reference number with the versions
that made it.
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "phylo"
TREE = ROOT / "tests" / "data" / "trees" / "10kTrees_Primates_v3_consensus.nex"

# The real teeth, the tips of the 10kTrees tree that stand for their species, and whether
# the species eats leaves (Colobus and the gelada, a grazer) or not.
TEETH = {
    "Cercocebus_atys_89373.ply": ("Cercocebus_torquatus_atys", "other"),
    "Cercopithecus_mitis_452554.ply": ("Cercopithecus_mitis", "other"),
    "Colobus_guereza_1938-9-9-4.ply": ("Colobus_guereza", "folivore"),
    "Theropithecus_gelada_1963-58.ply": ("Theropithecus_gelada", "folivore"),
    "molar_Tooth.ply": ("Chlorocebus_pygerythrus", "other"),
    "callicebus_ariadne.ply": ("Callicebus", "other"),
}


def real_traits() -> None:
    sys.path.insert(0, str(ROOT / "src"))
    import dnekit

    paths = [ROOT / "tests" / "data" / "meshes" / name for name in TEETH]
    frame = dnekit.measure(paths, ["dne", "rfi", "opcr"], preset="molar", orient="cervix")
    rows = ["taxon\tgroup\tdne\trfi\topcr"]
    for (taxon, group), (_, row) in zip(TEETH.values(), frame.iterrows(), strict=True):
        rows.append(f"{taxon}\t{group}\t{row.dne!r}\t{row.rfi!r}\t{row.opcr!r}")
    (OUT / "real_traits.tsv").write_text("\n".join(rows) + "\n")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    real_traits()
    subprocess.run(
        ["Rscript", str(ROOT / "tools" / "phylo_reference.R"), str(TREE), str(OUT)], check=True
    )


if __name__ == "__main__":
    main()
