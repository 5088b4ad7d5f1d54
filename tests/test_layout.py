"""The tree shows the layers (fortran/README.md): each folder of the core
uses only the folders above it in the README's table, and every source is
built (listed in its folder's meson.build) so none is left behind."""

import re

from conftest import ROOT

FORTRAN = ROOT / "fortran"
#: Generated modules, by the folder whose meson.build makes them.
GENERATED = {"sph_settings": "tables", "sph_case_type": "tables", "sph_record": "tables",
             "sph_build_info": "output"}
#: Modules of no folder the sources may use: the compiler's.
OUTSIDE = {"iso_fortran_env", "iso_c_binding", "ieee_arithmetic", "omp_lib"}


def layers() -> list[str]:
    """The folders in the order of the README's table."""
    table = (FORTRAN / "README.md").read_text()
    return re.findall(r"^\| `(\w+)/` ", table, re.MULTILINE)


def test_the_readme_lists_every_folder():
    folders = sorted(p.name for p in FORTRAN.iterdir() if p.is_dir())
    assert sorted(layers()) == folders
    for folder in folders:
        assert (FORTRAN / folder / "README.md").exists(), folder


def test_each_folder_uses_only_the_folders_above_it():
    order = layers()
    home = dict(GENERATED)
    sources = sorted(FORTRAN.glob("*/*.f90")) + sorted(FORTRAN.glob("*/*.f90.in"))
    for path in sources:
        for module in re.findall(r"^\s*module\s+(\w+)\s*$", path.read_text(), re.MULTILINE | re.IGNORECASE):
            home[module.lower()] = path.parent.name
    wrong = []
    for path in sources:
        folder = path.parent.name
        for module in re.findall(r"^\s*use\s+(\w+)", path.read_text(), re.MULTILINE | re.IGNORECASE):
            used = home.get(module.lower())
            if used is None:
                if module.lower() not in OUTSIDE:
                    wrong.append(f"{path.relative_to(ROOT)} uses {module}, a module of no folder")
            elif order.index(used) > order.index(folder):
                wrong.append(f"{path.relative_to(ROOT)} uses {module} ({used}/)")
    assert not wrong, "\n".join(wrong)


def test_every_source_is_in_its_folders_meson_build():
    for folder in layers():
        meson = (FORTRAN / folder / "meson.build").read_text()
        for path in (FORTRAN / folder).iterdir():
            if path.suffix in (".f90", ".in", ".toml"):
                assert f"'{path.name}'" in meson or f"'{path.stem}" in meson, path
    package = ROOT / "python" / "sphchannel"
    listed = (package / "meson.build").read_text()
    for path in package.glob("*.py"):
        assert f"'{path.name}'" in listed, f"{path.name} is not installed"


def test_the_generated_modules_use_only_the_layers_below_the_tables(tmp_path):
    # The tables' Fortran is written at build time: generate it here and
    # read its `use` lines like those of the sources.
    import subprocess
    import sys

    order = layers()
    home = {}
    for path in FORTRAN.glob("*/*.f90"):
        for module in re.findall(r"^\s*module\s+(\w+)\s*$", path.read_text(), re.MULTILINE | re.IGNORECASE):
            home[module.lower()] = path.parent.name
    for table in ("settings", "derived", "measures"):
        out = tmp_path / f"{table}.f90"
        subprocess.run([sys.executable, str(FORTRAN / "tables" / "generate_tables.py"), table,
                        str(FORTRAN / "tables" / f"{table}.toml"), str(out),
                        str(tmp_path / f"{table}.json")], check=True)
        for module in re.findall(r"^\s*use\s+(\w+)", out.read_text(), re.MULTILINE | re.IGNORECASE):
            used = home.get(module.lower(), GENERATED.get(module.lower()))
            if used is not None:
                assert order.index(used) <= order.index("tables"), (table, module, used)


def test_no_hand_written_source_is_over_500_lines():
    """A file that long holds more than one idea (the project's style):
    split it where the ideas part. Generated sources are not counted."""
    sources = [*FORTRAN.glob("*/*.f90"), *FORTRAN.glob("*/*.f90.in"),
               *(ROOT / "python").rglob("*.py"), *(ROOT / "benchmarks").glob("*.py"),
               *(ROOT / "scripts").glob("*.py"), *(ROOT / "tests").glob("*.py")]
    long = {str(p.relative_to(ROOT)): n for p in sources
            if (n := len(p.read_text().splitlines())) > 500}
    assert not long, long
