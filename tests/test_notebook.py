"""Every shipped notebook (docs/notebooks/*.ipynb) runs top to bottom in a fresh kernel of this environment.

The kernel is this interpreter (a kernelspec written to a temporary JUPYTER_PATH, ahead of any other
``python3``), started in a temporary folder; the notebooks' own cells assert the physics (eq. 14's
rest point and overshoot against the simulation, the exercise's ζ = 1).
"""

import base64
import json
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "docs" / "notebooks").glob("*.ipynb"))


@pytest.fixture
def this_python_kernel(tmp_path, monkeypatch):
    spec = tmp_path / "jupyter" / "kernels" / "python3"
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": "vbic-demo", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    work = tmp_path / "work"
    work.mkdir()
    return work


def test_there_is_a_notebook():
    assert [p.name for p in NOTEBOOKS] == ["tour.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, cell.source[:60]
    first = next(cell for cell in nb.cells if cell.cell_type == "code")
    assert "%pip install" in first.source and "vbic-demo" in first.source  # Colab's line, at the top


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom(path, this_python_kernel):
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(this_python_kernel)}}
    )
    client.execute()  # CellExecutionError (with the cell and its traceback) if any cell fails
    outputs = [out for cell in nb.cells if cell.cell_type == "code" for out in cell.outputs]
    assert not [out for out in outputs if out.output_type == "error"]
    pngs = [base64.b64decode(out.data["image/png"]) for out in outputs if "image/png" in out.get("data", {})]
    assert len(pngs) >= 3 and all(png.startswith(b"\x89PNG") for png in pngs)  # dx(t), dy(t), the paper's figure
    html = [out.data["text/html"] for out in outputs if "text/html" in out.get("data", {})]
    assert any("<iframe" in page for page in html)  # the inline replay


def test_the_readme_notebook_lines_run():
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme.split("## In a notebook", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert len([line for line in code.splitlines() if line]) == 5  # the README's five lines
    *lines, last = [line for line in code.splitlines() if line]
    scope: dict = {}
    exec("\n".join(lines), scope)  # the README's own example, as a notebook runs it
    replay = eval(last.split("#")[0], scope)  # what the last cell shows
    assert scope["runs"].labels == ["B_o = 20 N s/m", "B_o = 100 N s/m", "B_o = 200 N s/m"]
    assert "<iframe" in replay._repr_html_()
