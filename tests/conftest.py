"""Shared pytest setup: a non-interactive matplotlib backend for every plot() in the suite."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
