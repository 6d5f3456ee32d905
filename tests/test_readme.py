"""The README stays true: its test command is what CI runs, its main-job command exists."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def fenced_commands(text: str) -> list[str]:
    lines, inside = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            inside = not inside
        elif inside and line.strip() and not line.startswith("#"):
            lines.append(line.strip())
    return lines


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    test_commands = [c for c in fenced_commands(readme) if "pytest" in c]
    assert test_commands, "README has no test command"
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_commands[0] in ci


def test_ci_installs_the_rl_extra_with_the_readme_s_command():
    readme = (ROOT / "README.md").read_text()
    rl = [c for c in fenced_commands(readme) if '".[rl]"' in c]
    assert len(rl) == 1 and "torch==" in rl[0], rl
    assert any(rl[0] in line for line in (ROOT / ".ci" / "run").read_text().splitlines())


def test_readme_main_job_is_a_real_command():
    readme = (ROOT / "README.md").read_text()
    assert "pip install . && baldwin reproduce" in readme
