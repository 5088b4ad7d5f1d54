"""The case files that ship with the package (the repository's cases/,
installed inside sphchannel): listed, copied, and found by name."""

from __future__ import annotations

import re
import shutil
from importlib import resources
from pathlib import Path

from .errors import CaseError


def shipped_cases() -> dict[str, Path]:
    """{name: path} of every shipped case file, by name without .nml."""
    folder = Path(str(resources.files("sphchannel").joinpath("cases")))
    if not folder.is_dir():
        return {}
    return {path.stem: path for path in sorted(folder.glob("*.nml"))}


def describe(path: Path) -> str:
    """What a case file is: the first sentence of its leading comment (a
    period that ends a line or is followed by a capital; "Fig. 3" and
    "... with" go on)."""
    words = []
    for line in path.read_text(encoding="utf-8").splitlines():
        text = line.strip()
        if not text.startswith("!"):
            break
        words.append(text.lstrip("!").strip())
    paragraph = " ".join(words)
    end = re.search(r"\.(?=\s+[A-Z]|$)", paragraph)
    return paragraph[:end.end()] if end else paragraph


def resolve_case(name: str | Path) -> Path:
    """A case file: `name` itself if such a file exists (a file always
    wins), else, for a bare name, the shipped case of that name (with or
    without .nml). A path with a folder that does not exist is returned as
    it is, for the core to report."""
    path = Path(name)
    if path.exists() or path.parent != Path("."):
        return path
    shipped = shipped_cases()
    stem = path.name.removesuffix(".nml")
    if stem in shipped:
        return shipped[stem]
    raise CaseError(f"case file {name}: cannot be opened (no such file, and no shipped case "
                    f"of that name; shipped: {', '.join(shipped) or 'none'})", "file")


def copy_cases(folder: Path) -> list[Path]:
    """Copies every shipped case into folder (made if missing); refuses to
    overwrite a file."""
    if folder.exists() and not folder.is_dir():
        raise CaseError(f"{folder} is a file, not a folder: nothing copied (give a folder "
                        "to copy the cases into)", "output")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CaseError(f"folder {folder} cannot be made ({error.strerror or error})", "output") \
            from None
    targets = [(path, folder / path.name) for path in shipped_cases().values()]
    existing = [str(target) for _, target in targets if target.exists()]
    if existing:
        raise CaseError(f"{', '.join(existing)} exists already: nothing copied", "output")
    for path, target in targets:
        shutil.copyfile(path, target)
    return [target for _, target in targets]
