"""EncDyn orchestrator: cipher binding, system graphs, co-simulation master, studies."""

__version__ = "0.1.0"
