import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def talos_file():
    return REPO / "balance" / "models" / "talos" / "talos.toml"
