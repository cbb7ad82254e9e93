import pytest

from helpers import assert_close


def test_assert_close_passes_inside_and_fails_outside():
    assert_close([1.0, 2.0], [1.0, 2.0 + 1e-9], rel=1e-8)
    with pytest.raises(AssertionError, match="exceeds"):
        assert_close(1.0, 1.1, rel=0.05)
