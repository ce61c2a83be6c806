"""The SHOP2 interpreter: reader, terms, model, compiler, prover, search, safe Lisp, loader.
May import: the standard library and ``plev_cli.errors`` only — nothing else of plev."""
