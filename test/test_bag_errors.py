# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Bad bags give a BagError naming the file and the problem, never a rosbags traceback."""

import shutil

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from uvms_sim_ros.bag import BagRecorder, open_bag
from uvms_sim_ros.bag.typestore import typestore
from uvms_sim_ros.errors import BagError

SUFFIX = {'mcap': '.mcap', 'sqlite3': '.db3'}


@pytest.fixture(scope='module')
def good_bags(tmp_path_factory):
    """One finalized bag per storage with 3000 odom messages (several MCAP chunks)."""
    root = tmp_path_factory.mktemp('good')
    odom = Odometry()
    odom.header.frame_id = 'world'
    odom.pose.pose.orientation.w = 1.0
    raw = serialize_message(odom)
    bags = {}
    for storage in SUFFIX:
        rec = BagRecorder(root / storage, storage, namespace='/uvms', threaded=False)
        for k in range(3000):
            rec.write('odom', raw, k * 1_000_000)
            if k % 1000 == 999:
                rec.flush()          # closes an MCAP chunk: the file has several
        rec.close()
        bags[storage] = root / storage
    return bags


def _damaged(good, tmp_path, storage, mutate):
    bag = tmp_path / 'bad'
    shutil.copytree(good[storage], bag)
    store = next(bag.glob('*' + SUFFIX[storage]))
    store.write_bytes(mutate(store.read_bytes()))
    return bag, store


def _check(exc_info, bag, *words):
    text = str(exc_info.value)
    assert str(bag) in text
    for word in words:
        assert word in text, text
    assert exc_info.value.path is not None


def test_missing_path(tmp_path):
    """A path that does not exist."""
    with pytest.raises(BagError) as info:
        open_bag(tmp_path / 'nope')
    _check(info, tmp_path / 'nope', 'no such bag')


def test_not_a_bag(tmp_path):
    """An empty directory and a file of another kind."""
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagError) as info:
        open_bag(tmp_path / 'empty')
    _check(info, tmp_path / 'empty', 'not a bag')
    (tmp_path / 'x.csv').write_text('t\n0\n')
    with pytest.raises(BagError) as info:
        open_bag(tmp_path / 'x.csv')
    _check(info, tmp_path / 'x.csv', 'not a bag')


@pytest.mark.parametrize('storage', SUFFIX)
def test_missing_storage_file(good_bags, tmp_path, storage):
    """metadata.yaml without its storage file."""
    bag = tmp_path / 'bad'
    shutil.copytree(good_bags[storage], bag)
    next(bag.glob('*' + SUFFIX[storage])).unlink()
    with pytest.raises(BagError) as info:
        open_bag(bag)
    _check(info, bag, 'no .mcap or .db3')


@pytest.mark.parametrize('storage', SUFFIX)
@pytest.mark.parametrize('how', ('truncated', 'garbage', 'empty', 'zeroed-middle'))
def test_damaged_storage(good_bags, tmp_path, storage, how):
    """Truncated, overwritten, emptied or partly zeroed storage files."""
    mutate = {
        'truncated': lambda d: d[:len(d) * 2 // 3],
        'garbage': lambda d: bytes((i * 7919) % 251 for i in range(len(d))),
        'empty': lambda d: b'',
        'zeroed-middle': lambda d: d[:len(d) // 3] + b'\0' * 4096 + d[len(d) // 3 + 4096:],
    }[how]
    bag, _ = _damaged(good_bags, tmp_path, storage, mutate)
    with pytest.raises(BagError) as info:
        open_bag(bag)
    _check(info, bag, 'corrupt')
    assert 'Traceback' not in str(info.value)


def test_truncated_mcap_recovers_complete_chunks(good_bags, tmp_path):
    """recover=True reads a truncated finalized MCAP up to its last complete chunk."""
    bag, _ = _damaged(good_bags, tmp_path, 'mcap', lambda d: d[:len(d) * 2 // 3])
    data = open_bag(bag, recover=True)
    assert data.recovered and len(data.odom) == 2000       # chunks of 1000 messages


def test_unfinalized_bare_mcap_file(good_bags, tmp_path):
    """A bare .mcap without footer is recovered; with recover=False it is an error."""
    bag, store = _damaged(good_bags, tmp_path, 'mcap', lambda d: d[:len(d) * 2 // 3])
    assert len(open_bag(store).odom) == 2000
    with pytest.raises(BagError) as info:
        open_bag(store, recover=False)
    _check(info, store, 'corrupt')


def test_bag_without_expected_topics(tmp_path):
    """A bag with only /clock: asking for odom names the missing topic and what is there."""
    rec = BagRecorder(tmp_path / 'bag', namespace='/uvms')
    rec.write_clock(0)
    rec.close()
    data = open_bag(tmp_path / 'bag')
    with pytest.raises(BagError) as info:
        data.require('/clock', 'odom')
    _check(info, tmp_path / 'bag', "'/uvms/odom'", "'/clock'")
    with pytest.raises(BagError, match='run_info'):
        data.require_run_info()


@pytest.mark.parametrize('storage', SUFFIX)
def test_type_mismatch(tmp_path, storage):
    """A known topic recorded with another type (written by another tool)."""
    bag = tmp_path / 'bag'
    plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
    with Writer(bag, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection('/uvms/odom', 'geometry_msgs/msg/PoseStamped',
                                     typestore=typestore())
        writer.write(conn, 0, serialize_message(PoseStamped()))
    with pytest.raises(BagError) as info:
        open_bag(bag)
    _check(info, bag, "'/uvms/odom'", 'geometry_msgs/msg/PoseStamped',
           'expected nav_msgs/msg/Odometry')


def test_bad_run_info(tmp_path):
    """run_info that is not the expected YAML."""
    rec = BagRecorder(tmp_path / 'bag')
    rec.write('run_info', typestore().types['std_msgs/msg/String'](data='dt: [1, 2'), 0)
    rec.close()
    with pytest.raises(BagError) as info:
        open_bag(tmp_path / 'bag')
    _check(info, tmp_path / 'bag', 'run_info')


def test_undecodable_message(tmp_path):
    """CDR bytes that do not decode as the topic's type."""
    rec = BagRecorder(tmp_path / 'bag')
    rec.write('odom', b'\x00\x01\x00\x00\x05', 7_000_000)
    rec.close()
    with pytest.raises(BagError) as info:
        open_bag(tmp_path / 'bag')
    _check(info, tmp_path / 'bag', "corrupt message on '/odom'", '0.007')
