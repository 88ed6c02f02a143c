"""Command-line subcommands (one module per family; see :mod:`flexwing.cli`)."""
