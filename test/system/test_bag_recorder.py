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

"""bringup --record over real DDS: the bag read back with mcap's own reader, not rosbags."""

import os
import subprocess
import sys

from aeq_ros.bag_writer import bag_qos, type_name
from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.episodes import episode_fields
from aeq_ros.messages.geometry import path_cells
from aeq_ros.topics import EPISODES, LATCHED, SUITE_TOPICS
from conftest import REPO, WAIT_S
from mcap.reader import make_reader
from nav_msgs.msg import OccupancyGrid
import pytest
from rclpy.serialization import deserialize_message
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
import yaml


def read_bag(folder):
    """Return the bag's metadata, and each topic's messages (deserialized, in order)."""
    with open(os.path.join(folder, 'metadata.yaml'), encoding='utf-8') as stream:
        metadata = yaml.safe_load(stream)['rosbag2_bagfile_information']
    types = {topic: msg_type for topic, msg_type, _ in SUITE_TOPICS}
    messages, channels = {}, {}
    for name in metadata['relative_file_paths']:
        with open(os.path.join(folder, name), 'rb') as stream:
            for schema, channel, message in make_reader(stream).iter_messages(log_time_order=True):
                channels[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
                messages.setdefault(channel.topic, []).append(deserialize_message(
                    message.data, types[channel.topic.lstrip('/')]))
    return metadata, messages, channels


def test_bag_qos_keeps_what_the_publisher_offers():
    latched, episodes = bag_qos(LATCHED), bag_qos(EPISODES)
    assert (latched.reliability, latched.durability, latched.depth) == (
        QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, 1)
    assert (episodes.history, episodes.depth) == (QosHistory.KEEP_LAST, EPISODES.depth)
    assert type_name(OccupancyGrid) == 'nav_msgs/msg/OccupancyGrid'


def test_bringup_records_every_topic_of_the_run(tmp_path):
    bag = tmp_path / 'run'
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.bringup', '--scene', 'scene1',
                           '--seed', '4', '--record', str(bag)], capture_output=True, text=True,
                          timeout=WAIT_S, cwd=REPO)
    assert done.returncode == 0, done.stdout + done.stderr
    assert 'recorder, monitor, gridmap stopped cleanly' in done.stdout.splitlines()[-1]
    metadata, messages, channels = read_bag(str(bag))
    assert metadata['version'] == 9 and metadata['storage_identifier'] == 'mcap'
    counted = {entry['topic_metadata']['name']: entry['message_count']
               for entry in metadata['topics_with_message_count']}
    assert set(counted) == {'/' + topic for topic, _, _ in SUITE_TOPICS}
    assert {topic: len(found) for topic, found in messages.items()} == {
        topic: count for topic, count in counted.items() if count}
    assert metadata['message_count'] == sum(counted.values())
    for topic, msg_type, _ in SUITE_TOPICS:
        if '/' + topic in channels:
            assert channels['/' + topic] == (type_name(msg_type), 'ros2msg', 'cdr')

    episodes = [episode_fields(status) for status in messages['/aeq/episode']]
    assert [episode['episode'] for episode in episodes] == list(range(300))
    assert len({episode['run_id'] for episode in episodes}) == 1
    assert [len(messages[topic]) for topic in ('/map', '/aeq/start', '/aeq/goal')] == [1, 1, 1]
    trainer = new_trainer(load_scene('scene1'), LearnerConfig(seed=4))
    trainer.train()
    plan = messages['/plan'][-1]
    assert path_cells(plan, messages['/map'][-1].info) == trainer.greedy_path()
    states = [status.message for array in messages['/diagnostics'] for status in array.status
              if status.name == 'learner']
    assert states[-1].startswith('finished')
    assert len(messages['/aeq/success_rate']) == 300
    size = sum(os.path.getsize(bag / name) for name in os.listdir(bag))
    print(f'bag of bringup --scene scene1: {size:,} bytes, {metadata["message_count"]} messages')


def test_an_existing_bag_folder_is_refused(tmp_path, start_node):
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.bringup', '--record', str(tmp_path)],
                          capture_output=True, text=True, timeout=WAIT_S, cwd=REPO)
    assert done.returncode == 2 and 'exists already' in done.stderr
    recorder = start_node('recorder', {'bag_path': str(tmp_path)})
    assert recorder.process.wait(timeout=WAIT_S) == 1
    assert 'refusing to start: bag_path: ' in recorder.output()
    assert 'exists already' in recorder.output()


def test_a_recorder_that_cannot_start_ends_bringup_at_once(tmp_path):
    # Nothing can make a folder in /proc, not even root; the learner, which waits for the
    # recorder, must not keep bringup waiting for ever.
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.bringup', '--record',
                           '/proc/aeq_ros_bag'], capture_output=True, text=True, timeout=WAIT_S,
                          cwd=REPO)
    assert done.returncode == 1, done.stdout + done.stderr
    assert 'refusing to start: bag_path: cannot write a bag in /proc/aeq_ros_bag' in done.stderr
    assert 'recorder ended early with code 1' in done.stdout.splitlines()[-1]


@pytest.mark.parametrize('parameters', [{}, {'bag_path': "''"}])
def test_a_recorder_without_a_bag_path_is_refused(start_node, parameters):
    recorder = start_node('recorder', parameters)
    assert recorder.process.wait(timeout=WAIT_S) == 1
    assert 'bag_path is empty' in recorder.output()


def test_a_bag_cut_by_a_full_disk_keeps_what_was_written_readable(tmp_path, client):
    import resource
    import signal
    from aeq_ros.topics import EPISODES
    from diagnostic_msgs.msg import DiagnosticStatus

    def full_disk():  # files of the recorder stop growing at 300 kB: a full disk, in effect
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (300_000, 300_000))

    bag, log_path = tmp_path / 'bag', tmp_path / 'recorder.log'
    with open(log_path, 'w') as log_file:
        recorder = subprocess.Popen([sys.executable, '-P', '-m', 'aeq_ros.nodes.bag_recorder',
                                     '--ros-args', '-p', f'bag_path:={bag}'],
                                    preexec_fn=full_disk, stdout=log_file,
                                    stderr=subprocess.STDOUT)
    watcher = client()
    publisher = watcher.node.create_publisher(DiagnosticStatus, 'aeq/episode', EPISODES)
    watcher.wait_for(lambda: publisher.get_subscription_count() >= 1, what='the recorder')
    sent = []

    def filling():
        sent.append(DiagnosticStatus(name='learner', message=f'{len(sent)} ' + 'x' * 10_000))
        publisher.publish(sent[-1])  # 10 kB more, until a write fails
        return 'recording stops' in log_path.read_text()
    watcher.wait_for(filling, what='a write to fail')
    recorder.send_signal(signal.SIGINT)
    assert recorder.wait(timeout=WAIT_S) == 1, log_path.read_text()
    log = log_path.read_text()
    assert 'the bag is cut: a write failed' in log and 'Traceback' not in log, log
    metadata, messages, _ = read_bag(bag)
    kept = messages['/aeq/episode']
    assert len(kept) >= 10 and metadata['message_count'] == len(kept), log
    assert [m.message for m in kept] == [m.message for m in sent[:len(kept)]]
    assert metadata['custom_data']['aeq_ros.cut'].startswith('a write failed')
