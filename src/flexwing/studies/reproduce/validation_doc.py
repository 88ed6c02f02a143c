"""docs/validation.md from the tables of a ``flexwing reproduce`` run.

    python -m flexwing.studies.reproduce.validation_doc OUT_DIR [--output docs/validation.md]
    python -m flexwing.studies.reproduce.validation_doc --check docs/validation.md

The document is a pure function of the run's CSV tables (and of the flexwing version and the
settings recorded in its manifest): :func:`render`.  It carries those CSV files verbatim at its
end, so ``--check`` can parse them back (:func:`parse`) and verify that rendering them again
gives the document byte for byte: the numbers shown are the run's, and nobody edited them by
hand.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from flexwing.studies.reproduce import paper
from flexwing.studies.reproduce.tables import display_rows

#: (stem, heading, text before the table) in the order of the document
SECTIONS = (
    ("paper_vs_flexwing", "The paper's numbers beside flexwing's",
     "Every number the paper prints (Table 1, §IV, §V) next to flexwing's. difference = flexwing − paper in the "
     "quantity's unit; Δ (%) relative to the paper."),
    ("table1_frequencies", "Table 1: natural frequencies",
     "The Tang & Dowell wing without and with the tip store. flexwing: modes about the static equilibrium under "
     "gravity at U = 0 (as the paper's NL model), and about the undeformed wing."),
    ("flutter_speeds", "Flutter speeds of the four approaches",
     "NACA 6315, tip store, root angle 0°, Risø aerodynamics linearised about each equilibrium. The paper prints no "
     "number for the incremental approach."),
    ("flutter_ratios", "Nonlinear against the other approaches", ""),
    ("fig09d_flutter_vs_u0", "Incremental approach: flutter speed versus the prestress speed (Fig. 9d)", ""),
    ("fig07ab_hardening", "Linear against nonlinear structure at 35 m/s (Fig. 7a-b)",
     "The paper: the nonlinear model is stiffer, by about 17 % at 35 m/s. Here (linear − nonlinear)/nonlinear. "
     "The lift is a follower load, which hardens little at this deflection (0.22 of the span), and the drag of "
     "the bent wing twists it nose up; docs/theory.md §10 gives the numbers and the sensitivities."),
    ("pazy_frequencies", "The Pazy wing: natural frequencies",
     "Not in the seed paper: the benchmark of the AePW3 large-deflection group (shipped case `pazy`, UM/NAST's "
     "beam model with skin). docs/three-dimensional-aerodynamics.md discusses these three tables."),
    ("pazy_static_5deg", "The Pazy wing: static tip displacement at root angle 5°",
     "Vertical displacement of the tip's half-chord point, % of the semispan: strip theory, Riso & Cesnik's tip "
     "loss and the lifting line on the deformed wing (15 strips, the tunnel's weight along the span), against the "
     "test (Avin et al. 2022) and UM/NAST (no weight)."),
    ("pazy_flutter", "The Pazy wing: the hump mode's onset and offset",
     "About the nonlinear equilibria, as the speed rises. Test at 5°: Drachinsky et al. 2022, speed raised; UM/NAST: "
     "tip loss. Strip theory has no hump: its entries are its first crossing, a flap-dominated mode."),
    ("lco_branch_points", "Post-flutter limit cycles by continuation: the Hopf point and the fold",
     "Not in the paper (announced for later work): the sub-critical behaviour near the flutter boundary, on the "
     "Tang & Dowell wing with tip store and NACA 0012 (`tang_dowell_naca0012`, Risø dynamic stall), whose twist "
     "mode flutters about its nonlinear equilibrium. The branch of periodic orbits of the full model followed "
     "from its Hopf point by continuation, each orbit's stability from its Floquet multipliers "
     "(docs/limit-cycles.md). The Hopf point is the flutter speed of the nonlinear approach; the stable cycles "
     "grow from it up to the fold, where the branch turns back as unstable cycles, the threshold beyond which a "
     "disturbance grows."),
    ("lco_branch_vs_marching", "Post-flutter limit cycles: time marching as a check of the branch",
     "Time marching of the full model started on the stable cycle (it must stay: amplitude within 1 %, frequency "
     "within 0.5 %), from the static equilibrium plus a tip twist (it moves onto the stable cycle, at the rate of "
     "the cycle's Floquet multiplier), and from 3 % inside and outside an unstable cycle below the flutter speed "
     "(the motion leaves it inwards, towards the equilibrium, and outwards, at the rate of its multiplier): the "
     "hysteresis, a disturbance larger than that cycle grows although the equilibrium is stable. "
     "docs/limit-cycles.md compares the stable cycles with 40 s runs: within 0.3 %."),
)
MARK = "<!-- flexwing-validation"
BEGIN_DATA = "## Data"


def _table_md(csv_text: str) -> str:
    import csv
    import io

    rd = csv.DictReader(io.StringIO(csv_text))
    cols = list(rd.fieldnames or [])
    rows = [{k: _num(v) for k, v in r.items()} for r in rd]
    heads, cells = display_rows(cols, rows)
    esc = lambda s: str(s).replace("|", "\\|")
    lines = ["| " + " | ".join(esc(h) for h in heads) + " |", "|" + "---|" * len(heads)]
    lines += ["| " + " | ".join(esc(c) for c in r) + " |" for r in cells]
    return "\n".join(lines)


def _num(v):
    if v == "":
        return None
    try:
        return float(v)
    except ValueError:
        return v


def render(tables: dict[str, str], *, version: str, quick: bool, source: str = "?") -> str:
    """The document from the CSV texts ``tables`` (by stem) of a run."""
    from flexwing.studies.reproduce.report import CHOICES

    settings = "quick settings: coarse grids and meshes" if quick else "full settings"
    out = [f"{MARK} version={version} settings={'quick' if quick else 'full'} source={source} -->",
           "# Validation against the seed paper", "",
           f"{paper.CITATION}.", "",
           "This page is generated by `python -m flexwing.studies.reproduce.validation_doc` from the tables of "
           f"`flexwing reproduce` (flexwing {version}, {settings}, source digest {source}); do not edit it by hand. The figures, "
           "and every table, are in the run's `report.html`. Tests check that this page is what the generator "
           "writes from the CSV data at its end. Run again on the same machine, the source gives this page to the "
           "last digit; on another processor (whose BLAS rounds otherwise) its numbers move within the tolerances "
           "of the solvers that found them: in the eighth or ninth digit for the equilibria, frequencies and flutter speeds, "
           "more for what the limit-cycle continuation locates to its own tolerance (the fold, the cycles the time "
           "marching starts from, and the per-period changes those runs measure).", ""]
    for stem, heading, text in SECTIONS:
        if stem not in tables:
            continue
        out += [f"## {heading}", ""]
        if text:
            out += [text, ""]
        out += [_table_md(tables[stem]), ""]
    out += ["## How the model was set up", ""] + [f"- {c}" for c in CHOICES] + [""]
    out += [BEGIN_DATA, "", "The CSV tables shown above, verbatim (`tables/NAME.csv` of the run).", ""]
    for stem, _, _ in SECTIONS:
        if stem in tables:
            out += [f"<details><summary>{stem}.csv</summary>", "", "```csv", tables[stem].rstrip("\n"), "```", "",
                    "</details>", ""]
    return "\n".join(out).rstrip("\n") + "\n"


def from_run(out_dir) -> str:
    """The document of the run in ``out_dir`` (its tables and manifest)."""
    out = Path(out_dir)
    man = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    tables = {}
    for stem, _, _ in SECTIONS:
        p = out / "tables" / f"{stem}.csv"
        if p.is_file():
            tables[stem] = p.read_text(encoding="utf-8")
    return render(tables, version=man.get("version", "?"), quick=bool(man.get("quick")),
                  source=man.get("source_digest", "?"))


_BLOCK = re.compile(r"<details><summary>([\w.-]+)\.csv</summary>\n\n```csv\n(.*?)\n```", re.S)


def parse(text: str) -> tuple[dict[str, str], str, bool, str]:
    """(tables, version, quick, source digest) carried by a generated document."""
    first = text.splitlines()[0] if text else ""
    m = re.match(rf"{re.escape(MARK)} version=(\S+) settings=(quick|full) source=(\S+) -->", first)
    if not m:
        raise ValueError("not a generated validation document (no header mark)")
    data = text[text.index(BEGIN_DATA):] if BEGIN_DATA in text else ""
    tables = {stem: body + "\n" for stem, body in _BLOCK.findall(data)}
    return tables, m.group(1), m.group(2) == "quick", m.group(3)


def check(text: str) -> bool:
    tables, version, quick, source = parse(text)
    return render(tables, version=version, quick=quick, source=source) == text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m flexwing.studies.reproduce.validation_doc", description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir", nargs="?", help="folder of a flexwing reproduce run")
    ap.add_argument("--output", "-o", help="write here (default: print)")
    ap.add_argument("--check", metavar="DOC", help="verify that DOC is what the generator writes from its data")
    args = ap.parse_args(argv)
    if args.check:
        ok = check(Path(args.check).read_text(encoding="utf-8"))
        print(f"{args.check}: {'generated, unchanged' if ok else 'DIFFERS from what its data renders to'}")
        return 0 if ok else 1
    if not args.out_dir:
        ap.error("give the folder of a reproduce run, or --check DOC")
    text = from_run(args.out_dir)
    if args.output:
        from flexwing.io.atomic import write_text

        write_text(Path(args.output), text)
        print(f"wrote {args.output}")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
