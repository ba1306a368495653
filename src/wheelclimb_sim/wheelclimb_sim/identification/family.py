"""The family of rigs that the simulate command can run side by side (``--family``).

Each member is a built-in parameter set and a contact model with its provenance
(docs/identification.md). The plausible set of the identification is empty so far, so the
family holds the report's own model, today's nominal elastic model and the one identified member.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Member:
    """One rig of the family."""

    name: str
    params: str  # a built-in parameter set name
    contact_model: str
    provenance: str


FAMILY = (
    Member("whset_rigid", "scale_rig", "rigid",
           "the report's own model: WHSET's rigid two-point contact (issue 4)"),
    Member("nominal_elastic", "scale_rig", "elastic",
           "today's nominal elastic contact (issue 11), no series compliance"),
    Member("fit_342", "scale_rig_fit_342", "elastic",
           "identified on 3.4.2 and 4.4 (identification.md, 'The identified member')"),
)  # fmt: skip
