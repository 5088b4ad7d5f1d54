"""Reading a run's files back, without the core. The core writes them
(``fortran/output/sph_output.f90``, ``sph_vtk.f90``, ``sph_checkpoint.f90``) for
both front ends; this module only reads, with its own readers of each
format."""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np

from .case import Case, settings_as_text
from .runner import Result, Snapshot


class OutputFolderError(ValueError):
    """A folder that does not hold a run's files, or holds damaged ones; the
    message names the file and says what is wrong."""


#: The checkpoint layout read_checkpoint reads (fortran/output/sph_checkpoint.f90).
CHECKPOINT_FORMAT = 6


def read_profiles(path: Path) -> dict[float, dict[str, np.ndarray]]:
    """profiles.csv (from either front end) as {t: {column: array}}, with
    the columns its header names (no u_exact for a scene with a body)."""
    with open(path, encoding="utf-8") as stream:
        columns = stream.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for t in np.unique(data[:, 0]) if data.size else []:
        rows = data[data[:, 0] == t]
        out[float(t)] = {name: rows[:, k] for k, name in enumerate(columns)}
    return out


_VTK_TYPES = {"Float64": "<f8", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1"}


def read_vtu(path: Path) -> dict[str, Any]:
    """A particles_NNNN.vtu of sphchannel's (appended raw data, UInt64
    headers) as {"t", "x", "y", "velocity", "density", "pressure", "u_exact"
    (where the scene has an exact solution), "kind"}."""
    raw = Path(path).read_bytes()
    marker = raw.index(b'<AppendedData encoding="raw">')
    start = raw.index(b"_", marker) + 1
    header = raw[:marker].decode() + "</VTKFile>"
    root = ElementTree.fromstring(header)
    if root.get("byte_order") != "LittleEndian" or root.get("header_type") != "UInt64":
        raise ValueError(f"{path}: not a little-endian UInt64-header VTK file")
    out: dict[str, Any] = {}
    time = root.find(".//FieldData/DataArray[@Name='TimeValue']")
    out["t"] = float(time.text) if time is not None else float("nan")
    for element in root.iter("DataArray"):
        if element.get("format") != "appended":
            continue
        at = start + int(element.get("offset"))
        (size,) = struct.unpack("<Q", raw[at:at + 8])
        values = np.frombuffer(raw[at + 8:at + 8 + size], dtype=_VTK_TYPES[element.get("type")])
        components = int(element.get("NumberOfComponents", "1"))
        out[element.get("Name")] = values.reshape(-1, components) if components > 1 else values
    out["x"], out["y"] = out["Points"][:, 0].copy(), out["Points"][:, 1].copy()
    return out


def read_pvd(path: Path) -> list[tuple[float, Path]]:
    """particles.pvd as [(t, file)], in its order."""
    root = ElementTree.parse(path).getroot()
    return [(float(d.get("timestep")), Path(path).parent / d.get("file"))
            for d in root.iter("DataSet")]


def read_checkpoint(path: Path) -> dict[str, Any]:
    """checkpoint.sphc as {"version", "text", "step", "x", "y", "u", "v",
    "rho", "p", "mass", "drho", "ax", "ay", "owner", "wraps", "wraps_y", "u_last",
    "v_last", "series_times", "source", "records", "warnings", "watch",
    "mach_warned", "forces", "torques", "force_rows", "n_fluid"} (of the
    particles stepped, the n_fluid fluid particles first; owner: 0 for a
    fluid particle, else its solid's id; records: one row of numbers a
    snapshot; forces and torques: each solid's at the step; force_rows: the
    rows of forces.csv written so far), after checking its CRC-32 (layout:
    ``fortran/output/sph_checkpoint.f90``)."""
    raw = Path(path).read_bytes()
    if raw[:8] != b"SPHCHKPT":
        raise ValueError(f"{path} is not a sphchannel checkpoint")
    version, payload_bytes = struct.unpack("<iq", raw[8:20])
    if version != CHECKPOINT_FORMAT:
        raise ValueError(f"{path} has format version {version}; this reader reads version "
                         f"{CHECKPOINT_FORMAT}")
    if payload_bytes < 0 or len(raw) != 28 + payload_bytes:
        raise ValueError(f"{path} is truncated or damaged")
    payload = raw[20:20 + payload_bytes]
    (crc,) = struct.unpack("<q", raw[20 + payload_bytes:])
    if crc != zlib.crc32(payload):
        raise ValueError(f"{path} is corrupted")
    at = 0

    def take(fmt: str, count: int = 1):
        nonlocal at
        size = struct.calcsize("<" + fmt) * count
        chunk = payload[at:at + size]
        at += size
        return chunk

    out: dict[str, Any] = {"format_version": version}
    (length,) = struct.unpack("<i", take("i"))
    out["version"] = take("c", length).decode()
    (length,) = struct.unpack("<q", take("q"))
    out["text"] = take("c", length).decode()
    out["step"], n, n_fluid, n_series = struct.unpack("<4i", take("4i"))
    for name in ("x", "y", "u", "v", "rho", "p", "mass", "drho", "ax", "ay"):
        out[name] = np.frombuffer(take("d", n), dtype="<f8")
    out["n_fluid"] = n_fluid
    out["owner"] = np.frombuffer(take("i", n), dtype="<i4")
    out["wraps"] = np.frombuffer(take("i", n), dtype="<i4")
    out["wraps_y"] = np.frombuffer(take("i", n), dtype="<i4")
    out["u_last"] = np.frombuffer(take("d", n_fluid), dtype="<f8")
    out["v_last"] = np.frombuffer(take("d", n_fluid), dtype="<f8")
    out["series_times"] = np.frombuffer(take("d", n_series), dtype="<f8")
    (length,) = struct.unpack("<q", take("q"))
    out["source"] = take("c", length).decode()
    n_records, n_fields = struct.unpack("<2i", take("2i"))
    out["records"] = np.frombuffer(take("d", n_records * n_fields), dtype="<f8").reshape(
        n_records, n_fields)
    (length,) = struct.unpack("<q", take("q"))
    out["warnings"] = take("c", length).decode()
    decades, warned = struct.unpack("<2i", take("2i"))
    crossed = np.frombuffer(take("d", 4), dtype="<f8")
    (rate,) = struct.unpack("<d", take("d"))
    (length,) = struct.unpack("<q", take("q"))
    out["watch"] = {"decades": decades, "warned": bool(warned), "crossed": crossed,
                    "rate": rate, "message": take("c", length).decode()}
    (out["mach_warned"],) = struct.unpack("<i", take("i"))
    (n_solids,) = struct.unpack("<i", take("i"))
    out["forces"] = np.frombuffer(take("d", 2 * n_solids), dtype="<f8").reshape(n_solids, 2)
    out["torques"] = np.frombuffer(take("d", n_solids), dtype="<f8")
    (out["force_rows"],) = struct.unpack("<i", take("i"))
    if at != len(payload):
        raise ValueError(f"{path}: {len(payload) - at} bytes left over after its last part")
    return out


def read_summary(folder: Path) -> dict[str, Any]:
    """A run's summary.json, or OutputFolderError saying what is wrong."""
    path = Path(folder) / "summary.json"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise OutputFolderError(f"{folder} holds no summary.json: not the output folder of "
                                "a run") from None
    except OSError as error:
        raise OutputFolderError(f"{path} cannot be read ({error.strerror or error})") from None
    try:
        summary = json.loads(text)
    except ValueError as error:
        raise OutputFolderError(f"{path} is not a complete summary (not valid JSON: {error}); "
                                "was the run killed while writing it?") from None
    missing = [k for k in ("settings", "derived", "snapshots", "outcome") if k not in summary]
    if missing:
        raise OutputFolderError(f"{path} is not a sphchannel summary (it has no "
                                f"{', '.join(missing)})")
    return summary


def load_output(folder: str | Path) -> Result:
    """A run's result from its folder, without the core: the settings and
    derived numbers and the measures from summary.json, the snapshots (the
    same fields as :func:`sphchannel.run`'s) from profiles.csv, or from the
    ParaView series when the run wrote no profiles."""
    folder = Path(folder)
    summary = read_summary(folder)
    case = Case(path=summary["case"], settings=summary["settings"],
                derived=summary["derived"], report="", text=settings_as_text(summary["settings"]),
                solids=summary.get("solids", []))
    result = Result(case=case, measures=summary["snapshots"], steps=summary["steps"],
                    wall_seconds=summary["wall_seconds"],
                    write_seconds=summary["write_seconds"], threads=summary["threads"],
                    neighbour_builds=summary.get("neighbour_builds", 0),
                    stepped_particles=summary.get("stepped_particles", 0),
                    outcome=summary["outcome"], out=folder,
                    checkpoint=Path(summary["checkpoint"]) if summary["checkpoint"] else None,
                    restarted_from=(Path(summary["restarted_from"]["checkpoint"])
                                    if summary["restarted_from"] else None),
                    start_step=(summary["restarted_from"]["step"]
                                if summary["restarted_from"] else 0),
                    warnings=list(summary["warnings"]),
                    early_warning=summary["early_warning"])
    steps = {e["t"]: e["step"] for e in result.measures}
    if (folder / "profiles.csv").exists():
        for t, columns in read_profiles(folder / "profiles.csv").items():
            if t not in steps:
                continue  # not a snapshot of this summary's record
            result.snapshots.append(Snapshot(t=t, step=steps[t], **{
                k: columns[k] for k in ("x", "y", "u", "v", "rho", "p")}))
    elif (folder / "particles.pvd").exists():
        for t, path in read_pvd(folder / "particles.pvd"):
            if t not in steps:
                continue  # the initial state, or a file of the run before a restart
            data = read_vtu(path)
            fluid = data["kind"] == 0
            result.snapshots.append(Snapshot(
                t=t, step=steps[t], x=data["x"][fluid], y=data["y"][fluid],
                u=data["velocity"][fluid, 0].copy(), v=data["velocity"][fluid, 1].copy(),
                rho=data["density"][fluid], p=data["pressure"][fluid]))
    return result
