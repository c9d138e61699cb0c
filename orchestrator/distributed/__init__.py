"""The mosaik engine: each site of a graph (placement: a component, or the components sharing a
"site") is a mosaik simulator in a process of its own (`encdyn serve`), reached over TCP or, on
this host, a Unix socket (address). fmusim
wraps a site's FMU instances as one simulator, serve runs them behind a listening socket, engine
is the master side (links: the connections to the simulators, with per-call timeouts and byte
counts; processes: the simulators a run starts; wire: a ciphertext as one value)."""
