"""Plain text tables and JSON output for the command line."""
import json
from typing import Any, Sequence


def table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Return rows as a plain aligned table; floats with 3 decimals, None as '-'.

    Numbers are right-aligned, text left-aligned.
    """
    def cell(v: Any) -> str:
        if v is None:
            return '-'
        if isinstance(v, float):
            return f'{v:.3f}'
        return str(v)

    text = [[cell(v) for v in r] for r in rows]
    numeric = [[v is None or isinstance(v, (int, float)) for v in r] for r in rows]
    widths = [max(len(h), *(len(r[i]) for r in text)) if text else len(h)
              for i, h in enumerate(headers)]
    lines = ['  '.join(h.ljust(w) for h, w in zip(headers, widths)),
             '  '.join('-' * w for w in widths)]
    lines += ['  '.join(c.rjust(w) if num else c.ljust(w) for c, w, num in zip(r, widths, n))
              for r, n in zip(text, numeric)]
    return '\n'.join(lines)


def dumps(data: Any) -> str:
    """Return data as indented JSON."""
    return json.dumps(data, indent=2)
