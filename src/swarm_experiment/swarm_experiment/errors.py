"""What the experiment executables' errors mean to a shell, written once: each package error they
let through and its exit code (:mod:`cyborg_common.cli`)."""

from __future__ import annotations

from cyborg_common.cli import EXIT_FAILED, ErrorKinds
from cyborg_common.config import CONFIG_ERRORS
from swarm_bag.bag import BAG_ERRORS

from .processes import GraphError

__all__ = ["ERRORS"]

ERRORS: ErrorKinds = (
    *BAG_ERRORS,
    *CONFIG_ERRORS,
    (GraphError, EXIT_FAILED),  # a node that would not start, or died
)
