"""Shared paths and fixtures of the Python package's tests (run from any directory)."""

import json
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SET_JSON = REPO / "sets" / "gao2014.tube.json"
SET_RON = REPO / "sets" / "gao2014.tube.ron"
FIXTURES = pathlib.Path(__file__).resolve().parent / "fixtures"


@pytest.fixture(scope="session")
def tubeset():
    import tubesynth

    return tubesynth.load_set(str(SET_JSON))


@pytest.fixture(scope="session")
def raw_json():
    return json.loads(SET_JSON.read_text())


@pytest.fixture
def tampered(tmp_path, raw_json):
    """The shipped set with y_Z halved: well-formed, but its check fails."""
    t = json.loads(json.dumps(raw_json))
    t["tube"]["y_z"] *= 0.5
    p = tmp_path / "tampered.tube.json"
    p.write_text(json.dumps(t))
    return p
