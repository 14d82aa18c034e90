"""Self-contacts sort whether or not they name a held object."""

from __future__ import annotations

from tasp_cli.world.selfcontact import SelfContact, contact_order


def test_contacts_with_and_without_a_held_object_sort() -> None:
    found = [SelfContact("left", "right", "j0"), SelfContact("left", "right"),
             SelfContact("left", "base")]
    assert sorted(found, key=contact_order) == [
        SelfContact("left", "base"), SelfContact("left", "right"),
        SelfContact("left", "right", "j0")]
