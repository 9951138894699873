"""Wiring of several contacts: one seabed and one structure per rock, each on its own slot.

With one rock the default wiring (``coupling.connections``) is the whole story. With several,
each rock is a *contact group*: its Seabed instance feeds its structural instance only, and
the pair feeds the ship's contact slot of the group's number (``fmus.common.ports``:
``contact_force_x`` is slot 1, ``contact_force_x_3`` slot 3). A soft bed under the rocks is
group 0: it feeds the ship's external force and moment and nothing else. Instances outside the
groups (the ship, a user's extra FMUs) keep the default wiring among themselves and feed every
group (the ship's pose reaches every seabed).

``group_wiring`` turns the default wiring into that one as lists of connections to remove and
to add, so the master, the exports and the checks all apply it as they apply a scenario's own
``[connections]``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from groundsim.fmus.common.ports import CONTACT_INPUT_STEMS, contact_slot_name

from .connections import Connection

#: the slot-1 names of the ship's per-contact inputs
SLOT_INPUTS = frozenset(f"{stem}_{c}" for stem, _, _ in CONTACT_INPUT_STEMS for c in "xyz")

#: the group of a soft bed that carries rocks: its soil reaction, no structure
BED_GROUP = 0


def group_wiring(
    default: Iterable[Connection], groups: Mapping[str, int]
) -> tuple[list[Connection], list[Connection]]:
    """(remove, add): what changes the ``default`` connections into the grouped wiring.

    ``groups``: instance -> contact group (``BED_GROUP`` or the slot number 1, 2, ...);
    instances not in it are shared. Between two grouped instances a connection stays only
    within one group. From a group k >= 1 to a shared instance only the slot inputs stay, moved
    to slot k (a rock's zero soil reaction does not reach the ship's external force, which a
    bed's may need); from the bed group only the inputs that are not slot inputs stay.
    """
    remove: list[Connection] = []
    add: list[Connection] = []
    for c in default:
        source = groups.get(c.source_instance)
        if source is None:
            continue  # shared outputs (the ship's pose) feed every group
        target = groups.get(c.target_instance)
        if target is not None:
            if source != target:
                remove.append(c)
            continue
        slot_input = c.target_name in SLOT_INPUTS
        if source == BED_GROUP:
            if slot_input:
                remove.append(c)
        elif not slot_input:
            remove.append(c)
        elif source != 1:
            remove.append(c)
            add.append(
                Connection(
                    c.source_instance,
                    c.source_name,
                    c.target_instance,
                    contact_slot_name(c.target_name, source),
                )
            )
    return remove, add
