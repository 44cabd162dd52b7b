"""Blackboard keys, in one place so who reads and who writes each is easy to find.

- ABORT_REQUEST: written by DrainAbortRequests (the only writer), read by
  AbortHandler, Replan and Verify. An AbortRecord once an abort has landed.
- STEP, PHASE: written by step sequences and skill behaviours as they start,
  read by ScriptedAbort (in_step triggers) and the status reply.
"""

from __future__ import annotations

NAMESPACE = "/executive"
ABORT_REQUEST = "abort_request"
STEP = "step"
PHASE = "phase"
