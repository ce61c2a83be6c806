"""plev's fuzz harness: a seeded corpus of mutated inputs (corpus.py, mutate.py), a worker that
runs them through the CLI in-process (worker.py), a supervisor that survives crashes and hangs
(harness.py) and the long run (run.py, ``make fuzz``).  See docs/fuzz.md."""
