"""Workloads and peer rows for benchmarks/compile_peers.py.

`workloads` builds expressions nobody here wrote (PyDy's pendulum, a SymPy issue
thread's polynomial) plus the chapter scene as plain expressions; `convert`
translates SymPy DAGs for the tools that need their own expression objects;
`rows` builds each tool the way a careful user of it would.
"""
