"""Every example of the README and of the documentation runs, so that a
renamed option, command or function fails here and not for a user.

Shell blocks (fenced ``console``) run line by line with bash in a scratch
folder that sees the repository's cases, benchmarks and .venv; each must
exit with status 0. Adjustments that keep them short: benchmark scripts
and sweeps get ``--quick`` (and a benchmark an --out in the scratch
folder); the set-up script, pip, pytest and sphinx lines are what CI runs
itself, so they are left out. Python blocks (fenced ``python``) run in
order, a page in one namespace, in the same folder. Blocks fenced ``text``
(a wheel build, a Dask cluster, output) are not run. The docstrings'
examples run as doctests. The settings page is generated from the
declarations when the site is built: its table is checked here against
them."""

import doctest
import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest
import sphchannel
from conftest import ROOT
from sphchannel.settings import namelist_groups, settings_schema

sys.path.insert(0, str(ROOT / "docs"))
from generate_pages import write_generated_pages

PAGES = [ROOT / "README.md"] + sorted(
    p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts and "_generated" not in p.parts)
FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)
#: Lines that CI runs itself (or that would install into the environment).
NOT_RUN = re.compile(r"(scripts/setup\.sh\s*$|-m pytest|pip install|-m sphinx|sphinx-build)")


def examples(page: Path) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(page.read_text())
            if m.group(1) in ("console", "python")]


def shell_lines(block: str) -> list[str]:
    """The commands of a block, continuation lines joined."""
    return [line for line in block.replace("\\\n", " ").splitlines() if line.strip()]


def adjusted(line: str, scratch: Path) -> str | None:
    """The command as run here, or None if it is not run."""
    line = re.sub(r"^bash scripts/setup\.sh && ", "", line)
    if NOT_RUN.search(line):
        return None
    command = line.split("#")[0].rstrip()
    if re.search(r"benchmarks/\w+\.py", command) and "--quick" not in command:
        command += f" --quick --out {scratch / 'benchmark'}"
    if re.search(r"sphchannel sweep ", command) and "--quick" not in command:
        command += " --quick"
    return command


def scratch_folder(tmp_path: Path) -> Path:
    for name in ("cases", "benchmarks", ".venv", "scripts"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def test_every_page_has_its_examples_fenced_by_language():
    # An indented block or an unlabelled fence would escape this file's runs.
    for page in PAGES:
        text = page.read_text()
        for match in re.finditer(r"^```(.*)$", text, re.MULTILINE):
            opening = match.group(1).strip()
            assert opening or text[:match.start()].count("```") % 2 == 1, \
                f"{page.relative_to(ROOT)}: a fence without a language"
        command = r"\n\n    (\.venv/|sphchannel|python|bash|import |pip )"
        assert not re.search(command, re.sub(FENCE, "", text)), \
            f"{page.relative_to(ROOT)}: an indented example (fence it: console, python or text)"


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_the_examples_of_a_page_run(page, tmp_path, monkeypatch):
    blocks = examples(page)
    if not blocks:
        pytest.skip("no examples")
    scratch = scratch_folder(tmp_path)
    monkeypatch.chdir(scratch)
    namespace: dict = {"__name__": "__docs__"}
    for language, block in blocks:
        if language == "python":
            # The page's own example, run as a reader would run it.
            exec(compile(block, f"{page.name} (python block)", "exec"), namespace)  # noqa: S102
            continue
        for line in shell_lines(block):
            command = adjusted(line, scratch)
            if command is None:
                continue
            done = subprocess.run(["bash", "-c", command], cwd=scratch, capture_output=True,
                                  text=True, timeout=600, check=False)
            assert done.returncode == 0, (
                f"{page.relative_to(ROOT)}: `{command}` exited with {done.returncode}\n"
                f"{done.stdout[-1500:]}\n{done.stderr[-1500:]}")


@pytest.mark.parametrize("module", ["sphchannel", "sphchannel.case", "sphchannel.runner",
                                    "sphchannel.exact"])
def test_the_docstring_examples_run(module, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    found = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS,
                            raise_on_error=False, verbose=False)
    assert found.attempted > 0 and found.failed == 0, found


def test_the_settings_page_is_the_declared_table(tmp_path):
    written = write_generated_pages(tmp_path)
    table = written[0].read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:]
    assert len(rows) == len(settings_schema())
    for row, entry in zip(rows, settings_schema()):
        cells = [cell.strip() for cell in row.strip("|").split("|")]
        assert cells[1] == f"`{entry['name']}`"
        if "range" in entry:
            assert cells[3] == entry["range"], entry["name"]
        if "choices" in entry:
            assert cells[3] == ", ".join(f"'{c}'" for c in entry["choices"]), entry["name"]
        assert cells[5] == entry["meaning"], entry["name"]
    settings_page = (ROOT / "docs" / "guide" / "settings.md").read_text()
    assert "_generated/settings_table.md" in settings_page
    # The command-line reference shows each command's own help.
    helps = {p.name: p.read_text() for p in written[2:]}
    assert "--restart" in helps["help_sphchannel_run.txt"]
    assert "--scheduler" in helps["help_sphchannel_sweep.txt"]
    assert "--set" in helps["help_sphchannel-fortran.txt"]


def test_the_api_reference_lists_every_public_name():
    reference = (ROOT / "docs" / "reference" / "api.md").read_text()
    for name in sphchannel.__all__:
        assert re.search(rf"\bsphchannel\.{name}\b", reference), name


def command_output(*args: str) -> str:
    done = subprocess.run([sys.executable, "-m", "sphchannel", *args], capture_output=True,
                          text=True, check=True, env={"COLUMNS": "80", "PATH": "/usr/bin:/bin"})
    return done.stdout


def test_every_group_setting_and_case_is_named_where_a_user_looks():
    """The namelist groups, the settings and the shipped cases come from
    their declarations; the pages and the help that name them by hand must
    keep up with the next one."""
    groups = [f"&{group}" for group in namelist_groups()]
    case_files = (ROOT / "docs" / "guide" / "case-files.md").read_text()
    run_help = command_output("run", "--help")
    listing = command_output("settings")
    for group in groups:
        assert f"`{group}`" in case_files, group
        assert group in run_help, group
        assert re.search(rf"^{group}$", listing, flags=re.MULTILINE), group
    for entry in settings_schema():
        assert re.search(rf"^  {entry['name']} ", listing, flags=re.MULTILINE), entry["name"]
    getting_started = (ROOT / "docs" / "getting-started.md").read_text()
    for case in sorted((ROOT / "cases").glob("*.nml")):
        assert f"`{case.stem}`" in getting_started, case.stem


def test_the_help_and_the_case_listing_fit_an_80_column_terminal(tmp_path):
    texts = {p.name: p.read_text() for p in write_generated_pages(tmp_path)[2:]}
    texts["sphchannel cases"] = command_output("cases")
    for name, text in texts.items():
        for line in text.splitlines():
            assert len(line) <= 80, (name, line)
