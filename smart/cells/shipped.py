"""The cells shipped with smart-tasks: the TOML files beside this one, by name."""

from pathlib import Path

HERE = Path(__file__).parent
CELLS = {p.stem: p for p in sorted(HERE.glob("*.toml"))}  # name → file
