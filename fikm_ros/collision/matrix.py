"""The allowed-collision matrix: which pairs of links are never checked, and why.

Generated as MoveIt Setup Assistant generates one, on link pairs: a pair is dropped when the
links are ``adjacent`` (a joint joins them), in ``default`` contact at the home
configuration, or ``never`` or ``always`` in contact over ``SAMPLES`` random configurations
within the joint limits (seeded: the same robot gives the same matrix). Pairs given by hand
(``collision_allow``) are dropped as ``allowed``. The matrix is cached by a hash of the
robot's shapes and joints, so a node starts without sampling again.
"""
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from fikm_ros.collision.distances import Measure, frame_poses
from fikm_ros.collision.shapes import Shape
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import Kinematics
from fikm_ros.kinematics.transforms import Array

SAMPLES = 2000  #: random configurations
SEED = 0
VERSION = 1  #: of the cache's format and the rules above

Pair = tuple[str, str]


def _pair(a: str, b: str) -> Pair:
    """Return the pair in a fixed order."""
    return (a, b) if a <= b else (b, a)


def cache_dir() -> Path:
    """Return where matrices are cached: ``$XDG_CACHE_HOME/fikm_ros`` (``~/.cache``)."""
    base = os.environ.get('XDG_CACHE_HOME') or str(Path.home() / '.cache')
    return Path(base) / 'fikm_ros'


def fingerprint(chain: Chain, shapes: list[Shape], adjacent: set[Pair]) -> str:
    """Return a hash of everything the matrix depends on."""
    h = hashlib.sha256(f'{VERSION} {SAMPLES} {SEED}'.encode())
    for j in chain.joints:
        h.update(json.dumps([j.name, j.kind, j.lower, j.upper, np.round(j.origin, 9).tolist(),
                             list(j.axis)]).encode())
    for s in shapes:
        h.update(json.dumps([s.link, s.k, np.round(s.offset, 9).tolist(), s.kind,
                             np.round(s.points, 9).tolist()]).encode())
    h.update(json.dumps(sorted(adjacent)).encode())
    return h.hexdigest()[:20]


def _samples(chain: Chain, count: int) -> Array:
    """Return count random configurations (count, n) within the limits (±π where none)."""
    rng = np.random.default_rng(SEED)
    lower = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    return rng.uniform(lower, upper, size=(count, chain.n))


def contacts(chain: Chain, shapes: list[Shape], pairs: list[tuple[int, int]],
             q: Array) -> set[tuple[int, int]]:
    """Return the shape pairs (of ``pairs``) that touch or overlap at q (n,)."""
    measure = Measure(shapes, pairs)
    rots, ps, _, _ = frame_poses(np.asarray(q, dtype=float), *Kinematics(chain).arrays)
    return {(n.a, n.b) for n in measure.near(measure.place(rots, ps), [], 1e-9)
            if n.distance <= 0.0}


def generate(chain: Chain, shapes: list[Shape], adjacent: set[Pair],
             samples: int = SAMPLES, progress: bool = False) -> dict[Pair, str]:
    """Return the dropped link pairs and why: adjacent, default, never or always."""
    links = sorted({s.link for s in shapes})
    dropped: dict[Pair, str] = {}
    for a, b in adjacent:
        if a in links and b in links:
            dropped[_pair(a, b)] = 'adjacent'
    shape_pairs = [(i, j) for i in range(len(shapes)) for j in range(i + 1, len(shapes))
                   if shapes[i].link != shapes[j].link
                   and _pair(shapes[i].link, shapes[j].link) not in dropped]
    for i, j in contacts(chain, shapes, shape_pairs, chain.home):
        dropped.setdefault(_pair(shapes[i].link, shapes[j].link), 'default')
    open_pairs = [(i, j) for i, j in shape_pairs
                  if _pair(shapes[i].link, shapes[j].link) not in dropped]
    hits: dict[Pair, int] = {_pair(shapes[i].link, shapes[j].link): 0 for i, j in open_pairs}
    measure, kin = Measure(shapes, open_pairs), Kinematics(chain)
    for count, q in enumerate(_samples(chain, samples)):
        if progress and count % 500 == 0:
            print(f'  allowed-collision matrix: {count}/{samples} configurations', flush=True)
        rots, ps, _, _ = frame_poses(q, *kin.arrays)
        touched = {_pair(shapes[n.a].link, shapes[n.b].link)
                   for n in measure.near(measure.place(rots, ps), [], 1e-9)
                   if n.distance <= 0.0}
        for p in touched:
            hits[p] += 1
    for p, n in hits.items():
        if n == 0:
            dropped[p] = 'never'
        elif n == samples:
            dropped[p] = 'always'
    return dropped


def load_or_generate(chain: Chain, shapes: list[Shape], adjacent: set[Pair],
                     progress: bool = False) -> dict[Pair, str]:
    """Return the matrix from the cache, or generate it and cache it (best effort)."""
    path = cache_dir() / f'acm-{fingerprint(chain, shapes, adjacent)}.json'
    try:
        return {_pair(a, b): why for a, b, why in json.loads(path.read_text())}
    except (OSError, ValueError, TypeError):
        pass
    dropped = generate(chain, shapes, adjacent, progress=progress)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f'.{os.getpid()}.tmp')
        tmp.write_text(json.dumps([[a, b, why] for (a, b), why in sorted(dropped.items())]))
        tmp.replace(path)
    except OSError:
        pass
    return dropped


def self_pairs(shapes: list[Shape], dropped: dict[Pair, str],
               allow: list[Pair] = ()) -> list[tuple[int, int]]:  # type: ignore[assignment]
    """Return the shape pairs (i, j) to check: different links, not dropped nor allowed."""
    skip = set(dropped) | {_pair(a, b) for a, b in allow}
    return [(i, j) for i in range(len(shapes)) for j in range(i + 1, len(shapes))
            if shapes[i].link != shapes[j].link
            and _pair(shapes[i].link, shapes[j].link) not in skip]
