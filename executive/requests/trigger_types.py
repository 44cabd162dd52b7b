"""std_srvs/srv/Trigger's request and response as pycdr2 types, so that the
CDR comes from a library, not from hand-packed bytes. (No postponed
annotations here: pycdr2 reads them as real types.)"""

from dataclasses import dataclass

from pycdr2 import IdlStruct
from pycdr2.types import uint8


@dataclass
class TriggerRequest(IdlStruct, typename="std_srvs/srv/Trigger_Request"):
    structure_needs_at_least_one_member: uint8 = 0


@dataclass
class TriggerResponse(IdlStruct, typename="std_srvs/srv/Trigger_Response"):
    success: bool
    message: str
