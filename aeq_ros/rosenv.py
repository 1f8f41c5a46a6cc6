# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Keep ROS 2 discovery on this machine and give each run a DDS domain of its own.

Every ROS process this project starts (tests, scripts, ``make`` targets) goes through here, so
nobody has to remember the network rule: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` defaults to
``LOCALHOST``, and ``ROS_DOMAIN_ID``, when unset, becomes a domain that no other aeq_ros run on
this machine holds. The claim is an advisory file lock that lives as long as the process holding
it (and, through ``exec``, the command it runs).

Run as ``python -m aeq_ros.rosenv COMMAND [ARGS...]`` to execute a command in such an environment.
This module does not import rclpy: it must act before ROS is initialised.
"""

import fcntl
import os
import random
import sys
import tempfile
from typing import MutableMapping, Optional

# Fast DDS maps a domain to UDP ports 7400 + 250 * id; ids up to 101 are safe on Linux with the
# default ephemeral port range. 0 is what an unconfigured ROS install uses, so leave it alone.
FIRST_DOMAIN_ID = 1
LAST_DOMAIN_ID = 101
LOCK_DIR = os.path.join(tempfile.gettempdir(), 'aeq_ros-domain-locks')

_held_locks = []  # file descriptors kept open so that the claims last as long as the process


def claim_free_domain_id(rng: Optional[random.Random] = None) -> int:
    """Lock and return a domain id that no other live aeq_ros process on this machine holds."""
    os.makedirs(LOCK_DIR, exist_ok=True)
    candidates = list(range(FIRST_DOMAIN_ID, LAST_DOMAIN_ID + 1))
    (rng or random.Random(os.getpid())).shuffle(candidates)
    for domain_id in candidates:
        fd = os.open(os.path.join(LOCK_DIR, f'{domain_id}.lock'), os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        os.set_inheritable(fd, True)
        _held_locks.append(fd)
        return domain_id
    raise RuntimeError(
        f'every ROS domain id from {FIRST_DOMAIN_ID} to {LAST_DOMAIN_ID} is held by another '
        f'aeq_ros run (locks in {LOCK_DIR})')


def ensure_local_ros_env(environ: MutableMapping[str, str] = os.environ) -> int:
    """Set discovery to LOCALHOST and a free domain id where the caller did not; return the id."""
    environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if not environ.get('ROS_DOMAIN_ID'):
        environ['ROS_DOMAIN_ID'] = str(claim_free_domain_id())
    return int(environ['ROS_DOMAIN_ID'])


def main(argv: Optional[list] = None) -> None:
    """Run a command with discovery on localhost and a domain id of its own."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        sys.exit('usage: python -m aeq_ros.rosenv COMMAND [ARGS...]')
    ensure_local_ros_env()
    try:
        os.execvp(argv[0], argv)
    except OSError as error:
        sys.exit(f'aeq_ros.rosenv: cannot run {argv[0]}: {error.strerror}')


if __name__ == '__main__':
    main()
