"""System graphs (docs/graph.md): the data model (model), loading and validation (load, with the
schema's messages in schema), the stepping order and its cycles (order), and ciphertext wiring
(wiring). The names below are the package's interface: `from encdyn.graph import load_graph`."""

from encdyn.graph.load import load_graph, read_json
from encdyn.graph.model import (
    ALGORITHMS,
    ENGINES,
    EXCHANGED_TYPES,
    FILE_SUFFIX,
    LIMB_BYTES,
    SAMPLE_TIME,
    Ciphertext,
    Component,
    Connection,
    Graph,
    ScalarLink,
    VarRef,
    as_path,
    is_file_parameter,
)
from encdyn.graph.order import dependency_order, feedthrough_cycle
from encdyn.graph.schema import schema
from encdyn.graph.wiring import ciphertexts_of, expand_connection, limb_of, scalar_links, variable_names

__all__ = [
    "ALGORITHMS",
    "ENGINES",
    "EXCHANGED_TYPES",
    "FILE_SUFFIX",
    "LIMB_BYTES",
    "SAMPLE_TIME",
    "Ciphertext",
    "Component",
    "Connection",
    "Graph",
    "ScalarLink",
    "VarRef",
    "as_path",
    "ciphertexts_of",
    "dependency_order",
    "expand_connection",
    "feedthrough_cycle",
    "is_file_parameter",
    "limb_of",
    "load_graph",
    "read_json",
    "scalar_links",
    "schema",
    "variable_names",
]
