"""Fixtures shared by the core tests."""

import pytest

from airis.core.mobile_manipulator import MobileManipulator, itri_mobile_manipulator


@pytest.fixture(scope="module")
def itri() -> MobileManipulator:
    return itri_mobile_manipulator()


@pytest.fixture(scope="module")
def itri_omni() -> MobileManipulator:
    return itri_mobile_manipulator("omni")
