"""Small arms shared by the tests of the mode bases."""

from __future__ import annotations

from flexarm.description import ArmDescription, FlexibleLink, Joint, TipPayload
from flexarm.dynamics import assemble_model
from flexarm.dynamics.model import ArmModel


def one_link_model(
    sigma: float, modes: int, basis: str, shafts: str | None = None
) -> ArmModel:
    """A one-link arm (0.6 m strip, hub, rotor and tip body), undamped, in ``basis``.

    ``shafts`` is the drive a drive basis is built for (``assemble_model``).
    """
    arm = ArmDescription(
        links=(
            FlexibleLink(
                length=0.6, linear_density=0.28, flexural_rigidity=5.4, modes=modes
            ),
        ),
        joints=(Joint(stiffness=sigma, hub_inertia=0.05, rotor_inertia=2e-3),),
        payload=TipPayload(mass=0.15, inertia=2e-3),
    )
    return assemble_model(arm, damping="none", basis=basis, shafts=shafts)
