"""The README's Python examples run as written."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow
@pytest.mark.parametrize("page", [README, README.parent / "docs" / "walking.md"], ids=lambda p: p.name)
def test_python_blocks_run(page):
    blocks = re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, str(page), "exec"), {})


def test_readme_quickstart_is_the_two_make_commands():
    text = README.read_text()
    quickstart = text.split("## Quickstart", 1)[1].split("##", 1)[0]
    commands = re.findall(r"^make (\w+)", quickstart, flags=re.M)
    assert commands == ["demo", "test"]
    ci = (README.parent / ".ci" / "run").read_text()
    assert "make test" in ci


@pytest.mark.slow
def test_readme_figures_reproduce_as_written(capsys, tmp_path):
    """The commands whose figures the README quotes, run as the README gives them."""
    from jacomp.cli import main

    text = README.read_text()
    command = re.search(r"^(jacomp stability scara4 .*--q \S+)$", text, flags=re.M).group(1)
    assert main(command.split()[1:]) == 0
    assert "largest stable Γ_P: 18.680 1/s" in capsys.readouterr().out
    assert "predicts 18.68 s⁻¹" in text and "gives 25.6 s⁻¹" in text
    assert main(["stability", "scara4", "--tasks", "foot:xy", "--gamma-p", "5"]) == 0
    assert "largest stable Γ_P: 25.6" in capsys.readouterr().out
    assert "within 1 mm at 1.18 s" in text
    assert main(["scara", "foot-out", "-o", str(tmp_path)]) == 0
    assert "settled to 1 mm at 1.18 s" in capsys.readouterr().out
