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
this machine holds. A variable set but empty counts as unset (rcl reads an empty discovery range
as SUBNET). The claim is an advisory file lock that lives as long as the process holding it
(and, through ``exec``, the command it runs); a domain the caller chose is held too, shared, so
that a later run claims another one.

Run as ``python -m aeq_ros.rosenv COMMAND [ARGS...]`` to execute a command in such an environment
(it says on stderr which domain the command got), or ``python -m aeq_ros.rosenv --print`` for a
line ``export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=N`` naming a domain free
now, to ``eval`` in every terminal that should share it. This module does not import rclpy: it
must act before ROS is initialised.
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


def hold_chosen_domain_id(domain_id: int) -> bool:
    """
    Hold a domain id the caller chose with a shared lock, so that claims pass it by.

    Several processes may share it; returns False when it cannot be held (outside the range
    claims use, or claimed exclusively by another run), which does not stop the caller using it.
    """
    if not FIRST_DOMAIN_ID <= domain_id <= LAST_DOMAIN_ID:
        return False
    os.makedirs(LOCK_DIR, exist_ok=True)
    fd = os.open(os.path.join(LOCK_DIR, f'{domain_id}.lock'), os.O_CREAT | os.O_RDWR, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return False
    os.set_inheritable(fd, True)
    _held_locks.append(fd)
    return True


def chosen_domain_id(environ: MutableMapping[str, str]) -> Optional[int]:
    """Return the ROS_DOMAIN_ID the caller set, None when unset or empty; refuse anything else."""
    text = environ.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return None
    if not text.isdigit():
        raise ValueError(f'ROS_DOMAIN_ID must be a whole number (a DDS domain id), got {text!r}')
    return int(text)


def ensure_local_ros_env(environ: MutableMapping[str, str] = os.environ) -> int:
    """Set discovery to LOCALHOST and a free domain id where the caller did not; return the id."""
    if not environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip():
        environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    domain_id = chosen_domain_id(environ)
    if domain_id is None:
        domain_id = claim_free_domain_id()
    else:
        hold_chosen_domain_id(domain_id)
    environ['ROS_DOMAIN_ID'] = str(domain_id)
    return domain_id


def export_line(environ: MutableMapping[str, str]) -> str:
    """Return the shell line that sets both variables as ``environ`` has them."""
    return (f"export ROS_AUTOMATIC_DISCOVERY_RANGE={environ['ROS_AUTOMATIC_DISCOVERY_RANGE']} "
            f"ROS_DOMAIN_ID={environ['ROS_DOMAIN_ID']}")


USAGE = ('usage: python -m aeq_ros.rosenv COMMAND [ARGS...]\n'
         '       python -m aeq_ros.rosenv --print   (an export line for eval, to share a domain)')


def main(argv: Optional[list] = None) -> None:
    """Run a command with discovery on localhost and a domain id of its own."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ('-h', '--help'):
        sys.exit(USAGE)
    try:
        chosen = chosen_domain_id(os.environ) is not None
        ensure_local_ros_env()
    except (ValueError, RuntimeError) as error:
        sys.exit(f'aeq_ros.rosenv: {error}')
    if argv == ['--print']:
        print(export_line(os.environ))
        return
    print(f'aeq_ros.rosenv: {export_line(os.environ)[len("export "):]} '
          f'({"set by the caller" if chosen else "a free domain, claimed"}); to watch from '
          'another terminal, set the same two variables', file=sys.stderr, flush=True)
    try:
        os.execvp(argv[0], argv)
    except OSError as error:
        sys.exit(f'aeq_ros.rosenv: cannot run {argv[0]}: {error.strerror}')


if __name__ == '__main__':
    main()
