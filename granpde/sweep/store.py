"""The sweep store: a folder with a manifest and append-only, checksummed record logs.

Layout::

    STORE/granpde-sweep.json    manifest: format, granpde version, the sweep and scene text
    STORE/records/*.log         one log per writer process and run

Each solved, refused or failed point is one record, appended with a single
``write`` (it reaches the operating system before the next solve starts, so
killing the process loses only the solves in flight); a record is framed by a
magic number, its length and a CRC-32, so a write cut short at the end of a log
is recognised and dropped, and a bad record anywhere else is reported as
corruption. :func:`open_store` (and ``xarray.open_dataset(STORE)``, through the
backend registered by granpde) reads all logs into one labelled
:class:`xarray.Dataset`; a point recorded twice keeps its first record.
"""

from __future__ import annotations

import datetime
import hashlib
import json
import math
import os
import socket
import struct
import uuid
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import io
from .spec import SweepSpec

FORMAT = "granpde-sweep"
FORMAT_VERSION = 1
MANIFEST = "granpde-sweep.json"
RECORDS = "records"
MAGIC = b"GPR1"
_FRAME = struct.Struct("<4sII")  # magic, payload length, CRC-32 of the payload
#: results kept as profiles along r (the rest of a solution's JSON result are scalars)
PROFILES = ("u_theta", "temperature", "nu", "pressure", "shear_rate", "inertial_number")
STATUSES = ("solved", "refused", "failed")


class StoreError(ValueError):
    """A store that is missing, foreign, corrupted or holds another sweep."""


def sweep_id(spec: SweepSpec) -> str:
    """Identity of a sweep: a hash of its file and base-scene text."""
    return hashlib.sha256((spec.text + "\0" + spec.base_text).encode()).hexdigest()[:16]


def create(path: str | os.PathLike, spec: SweepSpec) -> Path:
    """Make a new store for ``spec`` (refuses an existing path)."""
    from .. import __version__

    path = Path(path)
    if path.exists():
        msg = f"store {str(path)!r} already exists; pass --resume to finish it or choose " \
              "another --out"
        raise StoreError(msg)
    (path / RECORDS).mkdir(parents=True)
    io.write_json(path / MANIFEST, {
        "format": FORMAT, "format_version": FORMAT_VERSION, "granpde_version": __version__,
        "sweep_id": sweep_id(spec), "created": datetime.datetime.now(datetime.UTC).isoformat(),
        "dims": list(spec.dims), "shape": list(spec.shape), "chain": spec.chain_key,
        "axes": [{"key": a.key, "values": list(a.values),
                  "zip": [[k, list(v)] for k, v in a.zipped]} for a in spec.axes],
        "sweep_text": spec.text, "base_text": spec.base_text,
        "base": spec.base,
    })
    return path


def manifest(path: str | os.PathLike) -> dict:
    """The manifest of a granpde sweep store, or :class:`StoreError`."""
    path = Path(path)
    if not path.is_dir():
        msg = f"{str(path)!r} is not a granpde sweep store (no such folder)"
        raise StoreError(msg)
    file = path / MANIFEST
    if not file.is_file():
        msg = f"{str(path)!r} is not a granpde sweep store (no {MANIFEST})"
        raise StoreError(msg)
    try:
        data = json.loads(file.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        msg = f"store {str(path)!r} is corrupted: {MANIFEST} is not valid JSON ({err})"
        raise StoreError(msg) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        msg = f"{str(path)!r} is not a granpde sweep store ({MANIFEST} names another format)"
        raise StoreError(msg)
    if data.get("format_version") != FORMAT_VERSION:
        msg = (f"store {str(path)!r} has format version {data.get('format_version')!r}; "
               f"this granpde reads version {FORMAT_VERSION}")
        raise StoreError(msg)
    return data


def check_same_sweep(path: str | os.PathLike, spec: SweepSpec) -> dict:
    """The manifest of ``path`` if it holds ``spec``'s sweep (for ``--resume``)."""
    data = manifest(path)
    if data.get("sweep_id") != sweep_id(spec):
        msg = (f"store {str(path)!r} holds another sweep (its sweep or base-scene text "
               "differs); resume with the same files or choose another --out")
        raise StoreError(msg)
    return data


@dataclass
class Record:
    """One point's outcome: flat index, status, reason, scalars and profiles.

    Encoded as a small JSON header (index, status, reason, the names of the scalars and
    profiles) followed by the scalars and the profiles as little-endian float64 (bools and
    counts as floats, a missing value as NaN): bit for bit, and no float goes through text.
    """

    index: int
    status: str
    reason: str = ""
    scalars: dict | None = None
    profiles: dict | None = None

    def encode(self) -> bytes:
        scalars = self.scalars or {}
        profiles = [np.ascontiguousarray(v, dtype="<f8") for v in (self.profiles or {}).values()]
        schema = (tuple(scalars), tuple(self.profiles or ()), tuple(v.size for v in profiles))
        if schema not in _SCHEMAS:
            _SCHEMAS[schema] = json.dumps(
                {"x": schema[0], "p": [list(kv) for kv in zip(schema[1], schema[2],
                                                              strict=True)]},
                separators=(",", ":")).encode()[1:]
        head = b'{"i":%d,"s":%s,"why":%s,' % (self.index, json.dumps(self.status).encode(),
                                              json.dumps(self.reason).encode())
        head += _SCHEMAS[schema]
        values = np.array([np.nan if v is None else v for v in scalars.values()], dtype="<f8")
        payload = b"".join([struct.pack("<I", len(head)), head, values.tobytes(),
                            *(v.tobytes() for v in profiles)])
        return _FRAME.pack(MAGIC, len(payload), zlib.crc32(payload)) + payload

    @classmethod
    def decode(cls, payload: bytes) -> Record:
        (n,) = struct.unpack_from("<I", payload)
        head = payload[4:4 + n]
        split = head.rfind(b',"x":')  # a quote inside the reason is escaped: not a match
        if split < 0:
            msg = "record header has no schema"
            raise ValueError(msg)
        point = json.loads(head[:split] + b"}")
        names, sizes = _schema(head[split + 1:])
        offset = 4 + n
        values = np.frombuffer(payload, "<f8", len(names), offset).tolist()
        scalars = {k: (None if v != v else v) for k, v in zip(names, values, strict=True)}
        offset += 8 * len(names)
        profiles = {}
        for key, size in sizes:
            profiles[key] = np.frombuffer(payload, "<f8", size, offset)
            offset += 8 * size
        return cls(point["i"], point["s"], point["why"], scalars, profiles)


def _schema(text: bytes) -> tuple[list, list]:
    """Scalar names and (profile, size) pairs of an encoded schema (parsed once)."""
    parsed = _PARSED.get(text)
    if parsed is None:
        data = json.loads(b"{" + text)
        parsed = (data["x"], [(k, int(size)) for k, size in data["p"]])
        if len(_PARSED) < 256:
            _PARSED[text] = parsed
    return parsed


#: schemas read here, by their encoded text
_PARSED: dict[bytes, tuple[list, list]] = {}


#: encoded schemas (scalar names, profile names and sizes) of the records written here
_SCHEMAS: dict[tuple, bytes] = {}


class Writer:
    """Appends the records of one run of one chain to a fresh log of its own."""

    def __init__(self, path: str | os.PathLike, chain: int):
        name = f"{_prefix(chain)}{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:8]}.log"
        self.path = Path(path) / RECORDS / name
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_APPEND,
                           0o644)

    def append(self, record: Record) -> None:
        data = record.encode()
        if os.write(self._fd, data) != len(data):
            msg = f"short write to {self.path}"
            raise OSError(msg)

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _prefix(chain: int) -> str:
    return f"chain-{chain:06d}-"


def read_log(file: Path) -> Iterator[Record]:
    """Records of one log; a torn last record is dropped, a bad one elsewhere raises."""
    data = file.read_bytes()
    pos = 0
    while pos < len(data):
        if len(data) - pos < _FRAME.size:
            return  # torn: the frame header itself was cut short
        magic, size, crc = _FRAME.unpack_from(data, pos)
        end = pos + _FRAME.size + size
        if magic != MAGIC:
            msg = f"store is corrupted: {file.name} has no record at byte {pos}"
            raise StoreError(msg)
        if end > len(data):
            return  # torn: the last write was cut short
        payload = data[pos + _FRAME.size:end]
        if zlib.crc32(payload) != crc:
            if end == len(data):
                return
            msg = f"store is corrupted: the record at byte {pos} of {file.name} fails its checksum"
            raise StoreError(msg)
        try:
            yield Record.decode(payload)
        except (ValueError, KeyError, struct.error) as err:
            msg = f"store is corrupted: the record at byte {pos} of {file.name} is unreadable " \
                  f"({err})"
            raise StoreError(msg) from None
        pos = end


def records(path: str | os.PathLike, chain: int | None = None) -> dict[int, Record]:
    """The records of a store (or of one chain) by flat index (the first of duplicates)."""
    data = manifest(path)
    size = math.prod(data["shape"])
    out: dict[int, Record] = {}
    pattern = "*.log" if chain is None else f"{_prefix(chain)}*.log"
    for file in sorted((Path(path) / RECORDS).glob(pattern)):
        for rec in read_log(file):
            if not (0 <= rec.index < size) or rec.status not in STATUSES:
                msg = (f"store is corrupted: {file.name} holds a record for point "
                       f"{rec.index} with status {rec.status!r}")
                raise StoreError(msg)
            out.setdefault(rec.index, rec)
    return out


class Tail:
    """Follows the logs of a store as they grow: the status of each new record."""

    def __init__(self, path: str | os.PathLike):
        self.folder = Path(path) / RECORDS
        self.offsets: dict[Path, int] = {}
        self.seen: set[int] = set()

    def new(self) -> list[tuple[int, str]]:
        """(index, status) of the points recorded since the last call (first records only)."""
        out = []
        for file in sorted(self.folder.glob("*.log")):
            start = self.offsets.get(file, 0)
            with file.open("rb") as fh:
                fh.seek(start)
                data = fh.read()
            pos = 0
            while len(data) - pos >= _FRAME.size:
                magic, size, _ = _FRAME.unpack_from(data, pos)
                end = pos + _FRAME.size + size
                if magic != MAGIC or end > len(data):
                    break  # a record still being written (or corruption, reported on open)
                (n,) = struct.unpack_from("<I", data, pos + _FRAME.size)
                head = json.loads(data[pos + _FRAME.size + 4:pos + _FRAME.size + 4 + n])
                if head["i"] not in self.seen:
                    self.seen.add(head["i"])
                    out.append((head["i"], head["s"]))
                pos = end
            self.offsets[file] = start + pos
        return out
