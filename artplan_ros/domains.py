# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Reserve a ROS_DOMAIN_ID that no other test or benchmark process on this machine holds."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

# Domain ids Fast DDS can use on Linux without port clashes: 0-101 and 215-232.
DOMAIN_IDS = [*range(1, 102), *range(215, 233)]
LOCK_DIR = Path(os.environ.get('ARTPLAN_DOMAIN_LOCKS', '/tmp/artplan-domain-locks'))


def allocate_domain_id() -> tuple[int, object]:
    """(domain id, lock handle): an flock per id; the id is free again when the handle closes."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = (os.getpid() * 7) % len(DOMAIN_IDS)
    for i in range(len(DOMAIN_IDS)):
        domain = DOMAIN_IDS[(start + i) % len(DOMAIN_IDS)]
        handle = open(LOCK_DIR / f'{domain}.lock', 'w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        return domain, handle
    raise RuntimeError('no free ROS_DOMAIN_ID left on this machine')
