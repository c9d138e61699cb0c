"""Plaintext references, independent of the FMUs under test (docs/graph.md, "reference")."""
