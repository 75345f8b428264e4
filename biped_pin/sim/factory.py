"""Plants by name: the names a walk accepts, the default per base model, and the
check that a plant simulates the robot's base model.
"""

from __future__ import annotations

from collections.abc import Callable

from biped_pin.errors import InvalidParameter
from biped_pin.sim.held import ConstrainedPlant, IdealPlant, WeldedPlant
from biped_pin.sim.plant import Plant

PLANTS: dict[str, Callable[[], Plant]] = {"welded": WeldedPlant, "constrained": ConstrainedPlant, "ideal": IdealPlant}  # type: ignore[dict-item]
"""The plants by name; each plant says which base models it simulates."""


def default_plant(base: str) -> str:
    """The plant a robot of this base model walks in by default."""
    return "welded" if base == "welded" else "constrained"


CONTACT_PLANTS = ("contact-planar", "contact-3d")
"""The MuJoCo contact plants by name (:class:`biped_pin.sim.contact.ContactPlant`)."""


def get_plant(plant: str | Plant, base: str, friction: float = 1.0, push=None, k_dcm: float | None = None) -> Plant:
    """Resolve a plant name, and check that it simulates this base model.

    Args:
        plant: A name of :data:`PLANTS` or :data:`CONTACT_PLANTS`, or a plant.
        base: The robot's base model.
        friction: The floor's friction coefficient (the contact plants).
        push: A push (:func:`biped_pin.sim.push.check_push`) for a contact plant named here.
        k_dcm: The DCM stabiliser's gain [1/s] of the floating contact plant named here
            (its law ``"wbc"``; 3 when None).

    Raises:
        InvalidParameter: An unknown name, a plant for another base model, or a push for a
            plant that cannot take one.
    """
    if push is not None and not isinstance(plant, str) and hasattr(plant, "push"):
        raise InvalidParameter(f"a push with a plant object ({type(plant).__name__}): give the plant its own "
                               f"({type(plant).__name__}(push=...)), or name the plant ({' or '.join(CONTACT_PLANTS)})")
    if push is not None and not (isinstance(plant, str) and plant in CONTACT_PLANTS):
        raise InvalidParameter(f"a push needs a MuJoCo contact plant ({' or '.join(CONTACT_PLANTS)}), not "
                               f"{plant!r}: the held plants keep the feet on the floor whatever the force")
    if isinstance(plant, str) and plant in CONTACT_PLANTS:
        mode = plant.split("-")[1]
        if base == "floating":
            from biped_pin.sim.contact_floating import FloatingContactPlant

            if mode != "3d":
                raise InvalidParameter(f"plant = {plant!r}: the planar mode holds the base in the sagittal plane, and "
                                       "a floating robot's walk sways it sideways; expected 'contact-3d'")
            plant = FloatingContactPlant(friction, push=push,  # type: ignore[assignment]
                                         k_dcm=3.0 if k_dcm is None else k_dcm)
        else:
            from biped_pin.sim.contact import ContactPlant

            plant = ContactPlant(mode, friction, push=push)  # type: ignore[assignment]
    if plant == "constrained":
        plant = ConstrainedPlant(friction=friction)  # type: ignore[assignment]
    if plant == "ideal":
        plant = IdealPlant(friction)  # type: ignore[assignment]
    p = PLANTS[plant]() if isinstance(plant, str) and plant in PLANTS else plant
    if isinstance(p, str):
        raise InvalidParameter(f"plant = {plant!r}, expected one of {sorted(PLANTS) + list(CONTACT_PLANTS)}")
    if base not in p.bases:
        raise InvalidParameter(f"plant {p.name!r} simulates {' or '.join(p.bases)} bases; this robot's base is {base!r}")
    return p


__all__ = ["CONTACT_PLANTS", "PLANTS", "default_plant", "get_plant"]
