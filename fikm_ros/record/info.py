"""``fikm bag info``: what a bag holds."""
from typing import Any

import numpy as np

from fikm_ros.record.bag import Bag


def bag_info(bag: Bag) -> dict[str, Any]:
    """Return topics (type, count, rate), duration and the run's metadata."""
    times = np.array([m.log_time for m in bag.messages], dtype=np.int64)
    duration = float(times.max() - times.min()) * 1e-9 if times.size else 0.0
    topics = []
    for name, schema in sorted(bag.topics().items()):
        t = np.array([m.log_time for m in bag.messages if m.topic == name], dtype=np.int64)
        span = float(t.max() - t.min()) * 1e-9 if t.size > 1 else 0.0
        topics.append({'topic': name, 'type': schema, 'count': int(t.size),
                       'rate_hz': round((t.size - 1) / span, 2) if span > 0 else None})
    return {'file': str(bag.path), 'profile': bag.profile, 'complete': bag.complete,
            'messages': len(bag.messages), 'duration_s': round(duration, 3),
            'topics': topics, 'metadata': bag.metadata}
