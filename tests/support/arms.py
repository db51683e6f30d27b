"""Small arms shared by the tests (mode bases, kernels) and the benchmarks."""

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


def chain_arm(n_links: int, modes: int, *, gravity: float = 0.0) -> ArmDescription:
    """An n-link chain of Table 1-like links (aluminium strip 35 x 3 mm, 0.4 m each),
    ``modes`` per link; ``gravity`` [m/s^2] (the benchmarks' 5 x 5 arm: none)."""
    link = FlexibleLink(length=0.4, linear_density=0.2799, flexural_rigidity=5.434)
    joint = Joint(stiffness=300.0, hub_mass=0.3, hub_inertia=4e-4)
    return ArmDescription(
        links=(link,) * n_links,
        joints=(Joint(stiffness=300.0, hub_inertia=1.5e-4),) + (joint,) * (n_links - 1),
        payload=TipPayload(mass=0.1),
        gravity=gravity,
        name=f"{n_links}-link chain",
    ).with_modes(modes)
