"""What verifying a store reports, and the keyed digest that binds each chunk to its place.

Shared by the two kinds of store geardyn writes: sweep stores (`geardyn.sweep.verify`,
`geardyn.sweep.store`) and continuation stores (`geardyn.analysis.periodic.store`).
`VerifyReport` lists the `Problem`s found (a variable's damaged or missing chunk);
`StoreDamaged` refuses a store whose record cannot be read. `chunk_digest` is the
digest (BLAKE2b, keyed by the store's `store_id`) of a chunk's key and bytes: a chunk
moved to another index, or copied from another store of the same shape, decodes and
passes its CRC32C checksum but not its digest.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from .errors import GeardynError


def _count(n: int, noun: str) -> str:
    """"1 chunk", "2 chunks"."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


class StoreDamaged(GeardynError, ValueError):
    """A sweep store or a continuation store has damaged or missing chunks (or metadata)."""


@dataclass(frozen=True)
class Problem:
    """One damaged piece of a store: a variable's chunk (or the whole variable)."""

    variable: str
    chunk: int
    start: int
    stop: int
    reason: str

    dim: str = "points"  # what the chunk's indices count ("points", or "entries" of another dimension)

    def __str__(self) -> str:
        where = f" ({self.dim} {self.start}-{self.stop - 1})" if self.stop > self.start else ""
        return f"'{self.variable}' chunk {self.chunk}{where}: {self.reason}"


@dataclass
class VerifyReport:
    """What a sweep store or a continuation store holds: points, chunks, which are done, what is damaged."""

    store: str
    points: int
    chunk_size: int
    done: int = 0
    failed: int = 0
    problems: list[Problem] = field(default_factory=list)
    variables: int = 0  # how many variables were checked
    kind: str = "sweep store"
    complete: bool = True  # a continuation store: its branch finished (False: a partial store to resume)

    @property
    def ok(self) -> bool:
        """No damaged or missing chunk (a partial store can be ok: its undone chunks are just not computed)."""
        return not self.problems

    @property
    def chunks(self) -> int:
        return -(-self.points // self.chunk_size) if self.chunk_size else 0

    @property
    def damaged_chunks(self) -> list[int]:
        return sorted({p.chunk for p in self.problems})

    def summary(self) -> str:
        """One line: state of the store."""
        if self.kind == "continuation store":
            state = "intact" if self.ok else f"DAMAGED: {_count(len(self.problems), 'problem')}"
            what = (f"complete, {_count(self.points, 'point')}" if self.complete else
                    f"partial, {_count(self.points, 'point')} kept (continue it with --resume)")
            return f"continuation store '{self.store}': {state}; {what} ({_count(self.variables, 'variable')} checked)"
        state = "intact" if self.ok else f"DAMAGED: {len(self.damaged_chunks)} of {_count(self.chunks, 'chunk')}"
        failed = f", {self.failed} failed" if self.failed else ""
        return (f"sweep store '{self.store}': {state}; {self.done} of {_count(self.points, 'point')} done{failed} "
                f"({_count(self.variables, 'variable')} x {_count(self.chunks, 'chunk')} of "
                f"{_count(min(self.chunk_size, self.points) or self.chunk_size, 'point')} checked)")

    def __str__(self) -> str:
        return "\n".join([self.summary()] + [f"  {p}" for p in self.problems])


def chunk_digest(store_id: str, key: str, data: bytes) -> str:
    """The keyed digest (BLAKE2b, 8 bytes, hex) of the stored bytes `data` of the chunk
    `key` ("VARIABLE/c/I/..." inside the store) of the store `store_id`: a chunk moved
    to another index, or copied from another store of the same shape, decodes and passes
    its CRC32C but not this digest."""
    h = hashlib.blake2b(digest_size=8, key=store_id.encode()[:64])
    h.update(key.encode())
    h.update(b"\0")
    h.update(data)
    return h.hexdigest()


def _chunk_files(root: Path) -> dict[str, Path]:
    """Every chunk file of the store at `root` by its key (its path inside the store)."""
    return {f.relative_to(root).as_posix(): f for f in sorted(root.rglob("*"))
            if f.is_file() and f.name != "zarr.json"}


def store_digests(root: str | Path, store_id: str) -> dict[str, str]:
    """{chunk key: digest} of every chunk file of the store at `root`."""
    return {k: chunk_digest(store_id, k, f.read_bytes()) for k, f in _chunk_files(Path(root)).items()}


__all__ = ["VerifyReport", "Problem", "StoreDamaged", "chunk_digest", "store_digests"]
