"""Reading a Rerun recording back in tests: entity → its chunks as columns."""

from pathlib import Path

from rerun.chunk import RrdReader


def read_rrd(path: Path) -> dict[str, list[dict]]:
    """Entity path → its chunks, each as columns (name → values)."""
    out: dict[str, list[dict]] = {}
    for chunk in RrdReader(str(path)).store().stream().to_chunks():
        batch = chunk.to_record_batch()
        out.setdefault(chunk.entity_path, []).append(
            {
                name: col.to_pylist()
                for name, col in zip(batch.schema.names, batch.columns, strict=True)
                if name != "sim_time"
            }
        )
    return out


def column(chunks: list[dict], name: str, static: bool = False) -> list:
    """One column over the timed chunks, in tick order (or over the static chunks)."""
    if static:
        return [v for c in chunks if name in c and "tick" not in c for v in c[name]]
    rows = [
        (t, v) for c in chunks if name in c and "tick" in c for t, v in zip(c["tick"], c[name], strict=True)
    ]
    return [v for _, v in sorted(rows, key=lambda r: r[0])]
