"""The perceptual schema "get vectorfield": the fields of the leg being driven.

It asks the beacon (service ``/beacon/leg``) which leg the goal's route is on, then takes that
leg's fields from the field server's cache by key (arrays never cross the bus). Never blocks:
:meth:`GetVectorField.poll` returns None until the answer is there; a service error or timeout
and an unknown key raise, so the motor schema fails with the reason.
"""

from __future__ import annotations

from auranav.bus.bus import Bus
from auranav.bus.future import Future
from auranav.schemas.messages import LegGoal
from auranav.services.beacon_messages import BEACON_LEG, LegAnswer, LegQuery
from auranav.services.field_server import FieldSource, LegFields


class GetVectorField:
    """Find and load the fields of the current leg of a route.

    Parameters
    ----------
    fields : FieldSource
        The field server (or its cache) handing out :class:`LegFields` by key.
    timeout_s : float
        Beacon call timeout, in seconds of bus time.
    """

    def __init__(self, fields: FieldSource, timeout_s: float) -> None:
        self.fields = fields
        self.timeout_s = timeout_s
        self.leg: LegAnswer | None = None
        self.loaded: LegFields | None = None
        self._future: Future[LegAnswer] | None = None

    def setup(self, bus: Bus) -> None:
        """Create the beacon client.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._client = bus.service_client(BEACON_LEG, LegQuery, LegAnswer)

    def request(self, goal: LegGoal) -> None:
        """Ask for the leg of ``goal`` (forgets the previous one).

        Parameters
        ----------
        goal : LegGoal
            Route and last waypoint.
        """
        self.leg = None
        self.loaded = None
        query = LegQuery(goal.initial_tag, goal.target_tag, goal.last_tag)
        self._future = self._client.call(query, timeout_s=self.timeout_s)

    def poll(self) -> LegFields | None:
        """Return the leg's fields once known, else None.

        Returns
        -------
        LegFields or None

        Raises
        ------
        ServiceError, ServiceTimeout
            The beacon failed or did not answer in time.
        UnknownLegKey
            The field server has no fields for the leg's key.
        """
        if self.loaded is not None:
            return self.loaded
        if self._future is None:
            raise RuntimeError("get vectorfield polled before request(goal)")
        if not self._future.done():
            return None
        self.leg = self._future.result()
        self.loaded = self.fields.fields(self.leg.leg_key)
        return self.loaded
