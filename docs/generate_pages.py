"""The pages of the documentation that come from the program itself, written
at build time by conf.py: the settings table (from the declarations, through
``sphchannel settings --markdown``), the table of a snapshot's measures and
the help of every command."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from sphchannel.settings import measures_markdown, settings_markdown

#: The commands whose help the command-line reference shows, in its order.
HELP_COMMANDS = [
    ["sphchannel", "--help"],
    ["sphchannel", "run", "--help"],
    ["sphchannel", "sweep", "--help"],
    ["sphchannel", "plot", "--help"],
    ["sphchannel", "cases", "--help"],
    ["sphchannel", "settings", "--help"],
    ["sphchannel-fortran", "--help"],
]


def fortran_executable() -> str:
    """sphchannel-fortran next to the Python running the build, else on PATH."""
    beside = Path(sys.executable).parent / "sphchannel-fortran"
    found = str(beside) if beside.exists() else shutil.which("sphchannel-fortran")
    if found is None:
        raise RuntimeError("sphchannel-fortran not found: install sphchannel first")
    return found


def help_text(command: list[str]) -> str:
    if command[0] == "sphchannel":
        args = [sys.executable, "-m", "sphchannel", *command[1:]]
    else:
        args = [fortran_executable(), *command[1:]]
    done = subprocess.run(args, capture_output=True, text=True, check=True,
                          env={"COLUMNS": "80", "PATH": "/usr/bin:/bin"})
    return done.stdout


def write_generated_pages(folder: Path) -> list[Path]:
    """settings_table.md, measures_table.md and help_<command>.txt into
    folder; returns them."""
    folder.mkdir(exist_ok=True)
    written = [folder / "settings_table.md", folder / "measures_table.md"]
    written[0].write_text(settings_markdown(), encoding="utf-8")
    written[1].write_text(measures_markdown(), encoding="utf-8")
    for command in HELP_COMMANDS:
        path = folder / ("help_" + "_".join(w.lstrip("-") for w in command[:-1]) + ".txt")
        path.write_text(help_text(command), encoding="utf-8")
        written.append(path)
    return written
