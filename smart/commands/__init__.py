"""The subcommands of `smart`, one per file; each exposes ``add_parser(sub)``."""
