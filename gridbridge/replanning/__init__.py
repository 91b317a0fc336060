"""Replanning: planners that keep their search between calls, and the navigation loop.

* incremental search: the shared core and base (:mod:`~gridbridge.replanning.incremental`),
  :class:`DStarLite` (:mod:`~gridbridge.replanning.dstar_lite`) and :class:`LPAStar`
  (:mod:`~gridbridge.replanning.lpa_star`);
* real-time search: the shared look-ahead, base and :class:`RealTimeRun`
  (:mod:`~gridbridge.replanning.realtime`), :class:`LRTAStar`
  (:mod:`~gridbridge.replanning.lrta_star`) and :class:`RTAAStar`
  (:mod:`~gridbridge.replanning.rtaa_star`);
* :func:`navigate` (a robot that senses, replans and moves) with :class:`MapChange`,
  :class:`Navigation`, :class:`Frame` and :class:`FrameLog`
  (:mod:`~gridbridge.replanning.navigate`), driving the planners through the agents of
  :mod:`~gridbridge.replanning.agents` over the simulated robot of
  :mod:`~gridbridge.replanning.robot` (timed in compiled code by
  :mod:`~gridbridge.replanning.clock`).

Recorded navigations are drawn by :func:`gridbridge.animate` (:mod:`gridbridge.animation`).
"""

from __future__ import annotations

from gridbridge.replanning.dstar_lite import DStarLite
from gridbridge.replanning.lpa_star import LPAStar
from gridbridge.replanning.lrta_star import LRTAStar
from gridbridge.replanning.navigate import Frame, FrameLog, MapChange, Navigation, navigate
from gridbridge.replanning.realtime import RealTimeRun
from gridbridge.replanning.rtaa_star import RTAAStar

__all__ = ["DStarLite", "Frame", "FrameLog", "LPAStar", "LRTAStar", "MapChange", "Navigation",
           "RTAAStar", "RealTimeRun", "navigate"]
