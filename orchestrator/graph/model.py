"""The data model of a system graph: components (an FMU with its parameters), connections and
the experiment, as encdyn.graph.load builds them from a validated graph file."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn.modeldesc import start_value, variables_of

if TYPE_CHECKING:  # fmpy is imported where used: `encdyn --help` does not need it
    from fmpy.model_description import ModelDescription, ModelVariable

ALGORITHMS = ("jacobi", "gauss-seidel")
ENGINES = ("local", "mosaik")  # the in-process master, or each component a mosaik simulator process
SAMPLE_TIME = "Ts"  # the parameter of the sampled models (docs/fmu_contract.md)
EXCHANGED_TYPES = ("Real", "Integer", "Boolean", "Enumeration")  # what connections and records carry
LIMB_BYTES = 4  # a ciphertext limb is an fmi2Integer
FILE_SUFFIX = "File"  # a String parameter named *File is a path, relative to the graph file (keyFile)


@dataclass(frozen=True)
class VarRef:
    comp: str
    var: str

    def __str__(self) -> str:
        return f"{self.comp}.{self.var}"

    @staticmethod
    def parse(text: str) -> VarRef:
        comp, _, var = text.partition(".")
        return VarRef(comp, var)


@dataclass(frozen=True)
class Connection:
    """src -> dst; with `limbs` > 0 both are ciphertexts and every limb name[i] is connected;
    `binary`: both are FMI 3.0 Binary variables (one value, of its own size, per move);
    `initial`: a calculated parameter into a parameter, moved once, at initialization (the
    producer has initialized, the consumer not yet), never in a step."""

    src: VarRef
    dst: VarRef
    limbs: int = 0
    binary: bool = False
    initial: bool = False


@dataclass(frozen=True)
class ScalarLink:
    """One FMU variable into another: what a connection means to a master."""

    src: VarRef
    dst: VarRef
    src_vr: int
    dst_vr: int


@dataclass(frozen=True)
class Ciphertext:
    """A ciphertext variable of an FMU: the Integer variables name[1]..name[n] holding its packed
    limb array (header and value limbs, docs/graph.md)."""

    name: str
    causality: str
    limbs: tuple[ModelVariable, ...]  # limbs[i - 1] is name[i]


@dataclass
class Component:
    name: str
    fmu: Path
    md: ModelDescription
    parameters: dict[str, Any]  # values set on the FMU (graph values and overrides), typed
    ciphertexts: dict[str, Ciphertext] = field(default_factory=dict)

    def variable(self, name: str) -> ModelVariable:
        return variables_of(self.md)[name]

    def resolved_parameters(self) -> dict[str, Any]:
        """Every parameter of the FMU with the value this run uses (defaults filled in)."""
        out = {}
        for v in self.md.modelVariables:
            if v.causality == "parameter":
                out[v.name] = self.parameters.get(v.name, start_value(v))
        return out


@dataclass
class Graph:
    source: Path | None
    base_dir: Path
    components: dict[str, Component]
    connections: list[Connection]
    start: float
    stop: float
    step: float
    algorithm: str
    order: list[str]  # Gauss-Seidel step order (also the initialization order), resolved
    record: list[VarRef]
    reference: dict[str, Any] | None
    criteria: dict[str, float]
    data: dict[str, Any] = field(repr=False)  # the JSON with overrides and algorithm applied

    @property
    def name(self) -> str:
        return str(self.source) if self.source else "<graph>"

    @property
    def engine(self) -> str:
        return str(self.data["experiment"].get("engine", "local"))

    def n_steps(self) -> int:
        return round((self.stop - self.start) / self.step)

    def times(self) -> list[float]:
        return [self.start + k * self.step for k in range(self.n_steps() + 1)]

    def ciphertext_bytes_per_step(self) -> int:
        """Bytes of ciphertext limbs crossing FMU boundaries in one macro step (every connection
        moves its value once per step, whatever the algorithm; an initial connection only once)."""
        return LIMB_BYTES * sum(c.limbs for c in self.connections if not c.initial)



def is_file_parameter(pname: str, value: Any) -> bool:
    """A String parameter named *File (or "comp.*File") with a path in it."""
    return pname.endswith(FILE_SUFFIX) and isinstance(value, str) and bool(value)


def as_path(pname: str, value: Any, base: Path | None) -> Any:
    """A String parameter named *File is a path: made absolute against base (the graph's folder,
    or the working directory for --set), since the FMU does not run where the graph is. With no
    base (a model served from a serve's own directory) it stays as written: a relative path names
    a file in that directory, found by the serve (encdyn.distributed.fmusim)."""
    if base is not None and is_file_parameter(pname, value):
        return str((base / value).resolve())
    return value
