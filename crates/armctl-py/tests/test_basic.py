import armctl


def test_version():
    assert armctl.__version__ == "0.1.0"
