"""The mosaik engine: each component of a graph is a mosaik simulator in a process of its own
(`encdyn serve`), reached over TCP. fmusim wraps one FMU instance as a simulator, serve runs
them behind a listening socket, engine is the master side (links: the connections to the
simulators, with per-call timeouts and byte counts; processes: the simulators a run starts)."""
