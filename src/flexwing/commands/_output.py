"""What the commands write: the output paths checked before the work, the result files (and the
VTK files for ParaView) after it, and the notes printed about them.

Writing the files of a large result takes seconds (a 600-speed flutter sweep: about 4 s): it is
a stage of the command's progress (``writing results``), and each file is recorded in the
command run (:class:`flexwing.commands._progress.CommandRun`) when it is complete, so that an
interrupt says which files are kept and which are not written."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from flexwing.commands._common import FIGURE_SUFFIXES, check_figure_path, check_out_dir
from flexwing.commands._progress import WRITING, current_run


def check_outputs(args, *, plot_suffixes=FIGURE_SUFFIXES) -> None:
    """``--out`` (a folder that can be made and written) and ``--plot`` (an image in a folder that
    exists and can be written): checked before anything is computed (exit code 2 otherwise)."""
    check_out_dir(getattr(args, "out", None))
    check_figure_path(getattr(args, "plot", None), suffixes=plot_suffixes)


def save_result(args, name: str, doc=None, *, result=None, case=None, vtk: bool = True, folder=None,
                attrs=None) -> dict:
    """With ``--out DIR`` (or ``folder``): ``NAME.nc``, ``NAME.csv``, ``NAME.json``, ``NAME.case.toml``
    (see :mod:`flexwing.io.results`) and, for a result with a wing, the VTK files
    (:mod:`flexwing.io.vtk`); ``attrs``: global attributes added to NAME.nc.  Each file is
    written whole or not at all (a temporary file renamed into place).  Returns the paths
    written, by role."""
    out = folder if folder is not None else getattr(args, "out", None)
    if not out:
        return {}
    from flexwing.io.results import write_result

    run = current_run()
    progress = run.progress if run is not None else None
    stage = progress.stage(WRITING, None, "files") if progress is not None else contextlib.nullcontext()
    vtk_io = None
    if vtk and result is not None:
        from flexwing.io import vtk as vtk_io

        if not vtk_io.available():
            vtk_io = None
            note(args, "VTK files not written: they need meshio (pip install 'flexwing[results]')")
    with stage as st:

        def on_file(event: str, path: Path) -> None:
            if run is not None:
                if event == "planned":
                    run.planned(str(path), path)
                elif event == "dropped":
                    run.plan.pop(str(path), None)
                else:
                    run.written(str(path), path)
            if event == "written" and st is not None:
                st.advance(note=path.name)

        vtk_key = f"{Path(out) / name}:vtk"
        if run is not None and vtk_io is not None:
            run.planned(vtk_key, "the VTK files")
        files = write_result(out, name, doc, result=result, case=case, attrs=attrs, on_file=on_file)
        if vtk_io is not None:
            try:
                written = vtk_io.write_result_vtk(out, name, result, case=case)
            except KeyboardInterrupt:
                series = Path(out) / f"{name}_vtu"
                if run is not None and series.is_dir():
                    run.lose(f"{series.name}{'/'} holds part of a VTK series only (no {name}.pvd)")
                raise
            if run is not None:
                run.plan.pop(vtk_key, None)
                for path in written:
                    run.written(str(path), path)
            if written:
                files["vtk"] = written[0]
                if st is not None:
                    st.advance(note=written[0].name)
    return files


def save_unfinished(args, name: str, doc: dict, *, done: int, total: int, unit: str, result=None, case=None,
                    vtk: bool = True) -> dict:
    """The part of an interrupted sweep that was finished (``done`` of ``total`` ``unit``), as the
    result files of ``name``, marked unfinished: ``"unfinished"`` in the document (NAME.json) and
    an ``unfinished`` attribute of NAME.nc.  Nothing without ``--out`` or with nothing done."""
    if not getattr(args, "out", None) or done <= 0:
        return {}
    text = f"interrupted after {done} of {total} {unit}; the other {total - done} were not computed"
    doc = dict(doc, unfinished={"done": int(done), "requested": int(total), "unit": unit, "message": text})
    run = current_run()
    files = save_result(args, name, doc, result=result, case=case, vtk=vtk, attrs={"unfinished": text})
    if run is not None:
        run.lose(f"the result is unfinished: the {done} of {total} {unit} done (marked so in {name}.json and "
                 f"{name}.nc); the other {total - done} were not computed")
    return files


def note(args, text: str) -> None:
    """A note on stderr (not with --json: a script reads stdout, and the note is in the files)."""
    print(f"flexwing {args.command}: note: {text}", file=sys.stderr)
