"""The protocol contract, and the defaults every protocol inherits.

The runner (:mod:`clayflow.protocols.runner`), the registry, the CLI and the campaigns rely on
:class:`Protocol` and nothing else. A protocol is a frozen dataclass of its parameters that
writes a standalone deck; the runner runs that deck's cases, in-process or under ``mpirun``.

- ``kind``: names it (``"approach"``); its run folders record it as
  ``statepoint["inputs"]["protocol"]`` and its loop deck is ``deck/in.<kind>.lmp``;
- ``check()``: everything checkable before LAMMPS starts; returns what it measured;
- ``case_tags()``: the names of its cases (rotations, loads; an assembly run has one);
- ``write_deck(deck_dir)``: the standalone deck: each case's deck (:meth:`case_deck`), which
  writes its outputs under ``${out}`` (:meth:`case_output`) and defines the equal-style
  variables named in ``watch``, then the loop deck ``in.<kind>.lmp``;
- ``to_dict()``: every input, JSON-ready and the same on every machine (the statepoint id);
  ``resolved()``: what this machine resolved from them (recorded, not hashed);
- ``reporters(tag, run_dir)``: what the runner calls after each chunk besides its own NaN
  watch and progress line (crop drift, checkpoint pruning);
- resumable protocols (``resumable = True``) also write ``deck/in.<kind>.resume.lmp`` and
  checkpoints ``ckpt.<step>.restart`` in their output folder.
"""

from __future__ import annotations

from dataclasses import asdict, fields, is_dataclass, replace
from pathlib import Path
from typing import ClassVar, Protocol as TypingProtocol

from clayflow.laws import SphereLaw, pair_laws


class Reporter(TypingProtocol):
    """Called by the runner after each in-process chunk; raising stops the run."""

    def report(self, step: int, total_steps: int, watched: dict) -> None: ...


class Protocol(TypingProtocol):
    """What the runner needs of a protocol (see the module docstring)."""

    kind: ClassVar[str]
    watch: ClassVar[tuple[str, ...]]
    resumable: ClassVar[bool]

    def check(self) -> dict: ...

    def case_tags(self) -> list[str]: ...

    def write_deck(self, deck_dir: Path) -> list[Path]: ...

    def to_dict(self) -> dict: ...

    def resolved(self) -> dict: ...

    def case_deck(self, deck_dir: Path, tag: str) -> Path: ...

    def resume_deck(self, deck_dir: Path, tag: str) -> Path | None: ...

    def case_output(self, raw_dir: Path, tag: str) -> Path: ...

    def case_finished(self, output_dir: Path) -> bool: ...

    def reporters(self, tag: str, run_dir: Path) -> list[Reporter]: ...

    def describe(self, watched: dict) -> str: ...

    def blowup(self) -> tuple[str, str]: ...

    def failure_fix(self, cause: str) -> str | None: ...


class ProtocolBase:
    """Defaults of the contract: one deck per case ``deck/<tag>.lmp`` writing to
    ``raw/<tag>/``, nothing to resume, no reporters of its own."""

    kind: ClassVar[str] = "protocol"
    #: equal-style variables the runner reads after each chunk
    watch: ClassVar[tuple[str, ...]] = ()
    resumable: ClassVar[bool] = False
    #: fields that hold laws, platelets or start states (written by ``to_dict`` their own way)
    structured_fields: ClassVar[tuple[str, ...]] = ()

    def to_dict(self) -> dict:
        """Every plain input field as JSON-ready values (tuples as lists of floats)."""
        skip = set(self.structured_fields)
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self) if f.name not in skip}

    def resolved(self) -> dict:
        return {}

    def with_(self, **changes):
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)

    def case_deck(self, deck_dir: Path, tag: str) -> Path:
        return Path(deck_dir) / f"{tag}.lmp"

    def resume_deck(self, deck_dir: Path, tag: str) -> Path | None:
        return None

    def case_output(self, raw_dir: Path, tag: str) -> Path:
        return Path(raw_dir) / tag

    def case_finished(self, output_dir: Path) -> bool:
        """Whether LAMMPS finished this case although the status does not say so."""
        return False

    def reporters(self, tag: str, run_dir: Path) -> list[Reporter]:
        return []

    def describe(self, watched: dict) -> str:
        """The watched values in a progress line."""
        return "  ".join(f"{k} = {v:.4g}" for k, v in watched.items())

    def blowup(self) -> tuple[str, str]:
        """(what became NaN, the fix) for the runner's NaN watch."""
        return "a watched quantity", "reduce timestep_us (or let clayflow choose it)"

    def failure_fix(self, cause: str) -> str | None:
        """The fix for a LAMMPS failure of this ``cause`` (clayflow.engine.failures), when this
        protocol knows a better one than the engine's generic one (None: keep the generic one)."""
        return None


def _plain(value):
    if isinstance(value, tuple):
        return [float(x) for x in value]
    return asdict(value) if is_dataclass(value) else value


class PairLaws:
    """Mixin for protocol dataclasses with fields law, edge_face_law, edge_edge_law."""

    @property
    def laws(self) -> dict[str, SphereLaw]:
        """Law per type pair: face-face, edge-face, edge-edge."""
        return pair_laws(self.law, self.edge_face_law, self.edge_edge_law)

    @property
    def max_cutoff_um(self) -> float:
        """The longest cutoff of all pair laws (um): the range of the interaction."""
        return max(law.cutoff_um for law in self.laws.values())

    def laws_dict(self) -> dict:
        """The normal law per type pair, JSON-ready (protocols with tangential laws add theirs:
        :class:`~clayflow.protocols.backend.TangentialPairs`)."""
        return {"laws": {pair: law.to_dict() for pair, law in self.laws.items()}}

