"""The task subcommands of `smart` (run, check, graph), one per file."""
