"""Fault injection: faulty grips, drives, sensors, links and modules, and their detection times."""

from smart.faults.injector import FaultInjector, FaultReport
from smart.faults.spec import FaultKind, FaultSpec, parse_fault

__all__ = ["FaultInjector", "FaultKind", "FaultReport", "FaultSpec", "parse_fault"]
