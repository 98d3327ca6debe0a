"""Fixtures shared by the mobile-manipulation tests: the ITRI robot on both bases."""

import pytest

from airis.mobile_manipulation.mobile_manipulator import MobileManipulator, itri_mobile_manipulator


@pytest.fixture(scope="module")
def itri() -> MobileManipulator:
    return itri_mobile_manipulator()


@pytest.fixture(scope="module")
def itri_omni() -> MobileManipulator:
    return itri_mobile_manipulator("omni")
