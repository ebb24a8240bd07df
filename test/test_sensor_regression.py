# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Guard the sensor messages bit for bit against a stored stream.

``test/resources/sensor_reference.json`` holds the SHA-256 of every message of two fixed runs
(``test/resources/make_sensor_reference.py``: a synthetic state sequence handed to the sensor
stream as the node's loop hands it the model's states). Any change of a sensor output bit,
of the noise draws or of the message layout shows here.
"""

import hashlib
import importlib.util
import json
from pathlib import Path

import pytest

RESOURCES = Path(__file__).resolve().parent / 'resources'


def _generator():
    spec = importlib.util.spec_from_file_location('make_sensor_reference',
                                                  RESOURCES / 'make_sensor_reference.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GEN = _generator()
STORED = json.loads((RESOURCES / 'sensor_reference.json').read_text())


@pytest.mark.parametrize('name', sorted(GEN.CONFIGS))
def test_sensor_messages_equal_the_stored_stream(name):
    """Every message of the run, in order, with its tick and topic, has the stored digest."""
    got = GEN.messages(name)
    want = STORED[name]
    assert len(got) == len(want), f'{name}: {len(got)} messages, stored {len(want)}'
    for i, ((k, topic, data), (k_ref, topic_ref, digest)) in enumerate(zip(got, want)):
        assert (k, topic) == (k_ref, topic_ref), f'{name}: message {i}'
        assert hashlib.sha256(data).hexdigest() == digest, (
            f'{name}: message {i} on {topic} released at step {k} differs from the stored one')
