# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""The knowledge file: exact round trip, every refusal names its problem, atomic saves."""

from __future__ import annotations

import base64
import copy
import functools
import hashlib
import json
import os

from artplan_ros.core.experience import Experience
from artplan_ros.core.persistence import (_canonical, decode_state, encode_state, first_difference,
                                          FORMAT_NAME, FORMAT_VERSION, KnowledgeFileError,
                                          load_knowledge, load_knowledge_or_new, load_state,
                                          normalize_state, save_knowledge, save_state)
from artplan_ros.core.vision import VisionSensor
from knowledge_helpers import _scenarios, trained_experience
import numpy as np
import pytest


@functools.lru_cache(maxsize=None)
def _state() -> dict:
    return normalize_state(trained_experience(episodes=8).to_state())


def _doc() -> dict:
    return json.loads(encode_state(_state()))


def _resealed(doc: dict) -> bytes:
    """Return the document with a correct checksum again, so the deeper checks are reached."""
    doc['sha256'] = hashlib.sha256(_canonical(doc['experience'])).hexdigest()
    return json.dumps(doc).encode()


def _refused(data: bytes, *words: str) -> str:
    with pytest.raises(KnowledgeFileError) as info:
        decode_state(data, source='k.json')
    msg = str(info.value)
    assert msg.startswith('k.json: '), msg
    for w in words:
        assert w in msg, f'{w!r} not in {msg!r}'
    return msg


# --- round trip ------------------------------------------------------------------------


def test_round_trip_is_exact_and_the_loaded_robot_recalls_the_same(tmp_path):
    """Save + load gives the identical state; the loaded experience classifies and plans alike."""
    exp = trained_experience(episodes=8)
    assert exp.n_classes >= 2 and len(exp.library) >= 1
    path = tmp_path / 'robot.knowledge.json'
    save_knowledge(path, exp)
    again = load_knowledge(path)
    assert first_difference(again.to_state(), exp.to_state()) is None or \
        first_difference(normalize_state(again.to_state()),
                         normalize_state(exp.to_state())) is None
    vision = VisionSensor()
    for sc in _scenarios()[:12]:
        view = vision.structure_view(sc.grid, sc.start)
        r1, p1 = exp.recall(view, learn=False)
        r2, p2 = again.recall(view, learn=False)
        assert (r1.class_id, r1.choice) == (r2.class_id, r2.choice)
        assert p1 == p2
    assert again.knowledge_level() == exp.knowledge_level()
    assert again.episodes == exp.episodes


def test_file_is_versioned_json_without_pickle(tmp_path):
    """The file is one JSON document naming format and version; arrays are typed base64."""
    path = tmp_path / 'k.json'
    save_state(path, _state())
    doc = json.loads(path.read_text(encoding='utf-8'))
    assert doc['format'] == FORMAT_NAME and doc['version'] == FORMAT_VERSION
    w = doc['experience']['art']['weights']
    assert w['__ndarray__'] == '<f8' and len(w['shape']) == 2
    assert b'\x80\x04' not in path.read_bytes()


def test_empty_experience_round_trips(tmp_path):
    """A tabula-rasa robot (no classes yet) saves and loads."""
    save_knowledge(tmp_path / 'k.json', Experience())
    assert load_knowledge(tmp_path / 'k.json').n_classes == 0


def test_missing_file_gives_a_new_experience_and_a_bad_one_is_refused(tmp_path):
    """load_knowledge_or_new: absent -> factory(); present but broken -> KnowledgeFileError."""
    exp, loaded = load_knowledge_or_new(tmp_path / 'none.json', Experience)
    assert not loaded and exp.n_classes == 0
    (tmp_path / 'bad.json').write_text('{')
    with pytest.raises(KnowledgeFileError, match='not valid JSON'):
        load_knowledge_or_new(tmp_path / 'bad.json', Experience)


# --- refusals ---------------------------------------------------------------------------


@pytest.mark.parametrize('cut', [0, 1, 100, 1000, -2])
def test_truncated_file_is_refused(cut):
    """Any truncation is refused (as JSON, or as empty)."""
    data = encode_state(_state())
    _refused(data[:cut] if cut else b'', 'k.json')


def test_altered_weight_digit_is_refused_by_the_checksum():
    """A change that still parses (one base64 character of the weights) fails the checksum."""
    doc = _doc()
    w = doc['experience']['art']['weights']
    w['base64'] = ('B' if w['base64'][0] != 'B' else 'C') + w['base64'][1:]
    _refused(json.dumps(doc).encode(), 'checksum mismatch')


def test_other_version_is_refused():
    doc = _doc()
    doc['version'] = 2
    _refused(json.dumps(doc).encode(), 'format version 2 is not supported')


def test_not_a_knowledge_file_is_refused():
    _refused(b'{"scenarios": []}', 'not a knowledge file')
    _refused(b'\x80\x04\x95\x00', 'not UTF-8')


def test_weights_shape_not_matching_class_count_is_refused():
    """Cross-consistency inside the ART state: weights rows != n_classes."""
    doc = _doc()
    art = doc['experience']['art']
    art['n_classes'] += 1
    _refused(_resealed(doc), 'experience.art', 'shape')


def test_disallowed_dtype_is_refused():
    """Object arrays (a pickle route) and big-endian data are not accepted."""
    doc = _doc()
    doc['experience']['art']['counts']['__ndarray__'] = '|O'
    _refused(_resealed(doc), "dtype '|O' is not one of")


def test_array_byte_count_mismatch_is_refused():
    doc = _doc()
    w = doc['experience']['art']['weights']
    w['base64'] = base64.b64encode(base64.b64decode(w['base64'])[:-8]).decode()
    _refused(_resealed(doc), 'bytes of data for shape')


def test_nan_weight_is_refused():
    doc = _doc()
    w = doc['experience']['art']['weights']
    arr = np.frombuffer(base64.b64decode(w['base64']), dtype='<f8').copy()
    arr[3] = np.nan
    w['base64'] = base64.b64encode(arr.tobytes()).decode()
    _refused(_resealed(doc), 'NaN')


def test_weight_out_of_range_is_refused():
    doc = _doc()
    w = doc['experience']['art']['weights']
    arr = np.frombuffer(base64.b64decode(w['base64']), dtype='<f8').copy()
    arr[0] = 7.5
    w['base64'] = base64.b64encode(arr.tobytes()).decode()
    _refused(_resealed(doc), 'experience.art', 'weights')


def test_plan_for_unknown_class_is_refused():
    """Cross-consistency: a plan whose class the network does not have."""
    doc = _doc()
    plans = doc['experience']['plans']
    n = doc['experience']['art']['n_classes']
    plan = dict(next(iter(plans.values())), class_id=n + 3)
    plans[str(n + 3)] = plan
    _refused(_resealed(doc), f'plan for class {n + 3} but the ART network has only {n} classes')


def test_plan_with_bad_direction_is_refused():
    doc = _doc()
    plan = next(iter(doc['experience']['plans'].values()))
    plan['moves'][0][0] = 9
    _refused(_resealed(doc), 'direction', '0..3')


def test_unknown_key_is_refused():
    doc = _doc()
    doc['experience']['surprise'] = 1
    _refused(_resealed(doc), "unknown key(s) 'surprise'")


def test_missing_key_is_refused():
    doc = _doc()
    del doc['experience']['knowledge']
    _refused(_resealed(doc), 'missing key(s) knowledge')


def test_negative_episode_count_is_refused():
    doc = _doc()
    doc['experience']['episodes'] = -1
    _refused(_resealed(doc), 'experience.episodes', '>= 0')


def test_knowledge_history_longer_than_episodes_is_refused():
    doc = _doc()
    doc['experience']['episodes'] = 0
    _refused(_resealed(doc), 'solved episodes')


def test_nan_literal_and_duplicate_keys_are_refused():
    _refused(b'{"format": "artplan-knowledge", "version": NaN}', 'non-finite')
    _refused(b'{"format": "artplan-knowledge", "format": "artplan-knowledge"}', 'duplicate key')


def test_missing_directory_and_huge_file_are_refused(tmp_path, monkeypatch):
    with pytest.raises(KnowledgeFileError, match='no such knowledge file'):
        load_state(tmp_path / 'absent.json')
    with pytest.raises(KnowledgeFileError, match='is a directory'):
        load_state(tmp_path)
    import artplan_ros.core.persistence as persistence
    monkeypatch.setattr(persistence, 'MAX_FILE_BYTES', 1000)
    save_state(tmp_path / 'k.json', _state())
    with pytest.raises(KnowledgeFileError, match='larger than the 1000-byte limit'):
        load_state(tmp_path / 'k.json')


# --- atomic save --------------------------------------------------------------------------


def test_save_leaves_exactly_one_file(tmp_path):
    """No temporary file remains after a save."""
    save_state(tmp_path / 'k.json', _state())
    save_state(tmp_path / 'k.json', _state())
    assert sorted(os.listdir(tmp_path)) == ['k.json']


def test_failed_save_keeps_the_old_file_byte_for_byte(tmp_path):
    """A save that cannot write its temp file raises and leaves the old file untouched."""
    path = tmp_path / 'k.json'
    save_state(path, _state())
    before = path.read_bytes()
    os.mkdir(tmp_path / f'.k.json.{os.getpid()}.tmp')      # the temp path is blocked
    exp = trained_experience(episodes=9)
    with pytest.raises(KnowledgeFileError, match='cannot save knowledge'):
        save_knowledge(path, exp)
    assert path.read_bytes() == before


def test_unencodable_state_is_refused_before_touching_the_file(tmp_path):
    """A state that would not load (NaN reward) is never written."""
    path = tmp_path / 'k.json'
    save_state(path, _state())
    before = path.read_bytes()
    bad = copy.deepcopy(_state())
    bad['episodes'] = float('nan')
    with pytest.raises(KnowledgeFileError, match='non-finite'):
        save_state(path, bad)
    bad['episodes'] = -4
    with pytest.raises(KnowledgeFileError, match='experience.episodes'):
        save_state(path, bad)
    assert path.read_bytes() == before and sorted(os.listdir(tmp_path)) == ['k.json']


def test_stale_temp_of_a_dead_process_is_removed_but_a_live_ones_kept(tmp_path):
    """A crash mid-save leaves .k.json.<pid>.tmp; the next save removes it if that pid is gone."""
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)                                     # a pid that is certainly dead now
    dead = tmp_path / f'.k.json.{pid}.tmp'
    dead.write_text('half')
    live = tmp_path / f'.k.json.{os.getppid()}.tmp'
    live.write_text('in flight')
    save_state(tmp_path / 'k.json', _state())
    assert not dead.exists() and live.exists()


def test_file_without_a_newer_art_parameter_loads_with_its_default():
    """Check that a file lacking a parameter added since still loads (same ART state version)."""
    doc = _doc()
    params = doc['experience']['art']['params']
    name = sorted(params)[-1]
    del params[name]
    state = decode_state(_resealed(doc), source='k.json')
    assert name not in state['art']['params']
    doc = _doc()
    doc['experience']['art']['params']['no_such_param'] = 1
    _refused(_resealed(doc), 'experience.art', 'no_such_param')


def test_file_from_before_registration_loads_with_the_papers_reading(tmp_path):
    """
    Check that an old file loads with the paper's reading.

    Files written before `registration` existed hold networks of the paper's reading: they
    load as registration 'none' and recall exactly as before.
    """
    exp = trained_experience(episodes=8)          # the experience _doc() holds
    doc = _doc()
    del doc['experience']['art']['params']['registration']
    path = tmp_path / 'old.knowledge.json'
    path.write_bytes(_resealed(doc))
    back = load_knowledge(path)
    assert back.art.registration == 'none'
    view = VisionSensor().structure_view(_scenarios()[0].grid, _scenarios()[0].start)
    assert back.recall(view, learn=False)[0] == exp.recall(view, learn=False)[0]


def test_a_run_refused_just_after_the_holder_locked_still_names_the_holder(tmp_path):
    """Check the refusal waits for the name a holder writes right after it took the lock."""
    import fcntl
    import threading

    from artplan_ros.core.persistence import KnowledgeInUse, KnowledgeLock, lock_path

    know = tmp_path / 'k.json'
    fd = os.open(lock_path(know), os.O_RDWR | os.O_CREAT, 0o644)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)      # locked, its name not written yet
    writer = threading.Timer(0.1, os.pwrite, (fd, b'process 4242 on the other host\n', 0))
    writer.start()
    try:
        with pytest.raises(KnowledgeInUse) as refused:
            KnowledgeLock(know).acquire()
    finally:
        writer.join()
        os.close(fd)
    assert 'in use by process 4242 on the other host;' in str(refused.value), refused.value
