"""Every folder of the repository that code names, in one place.

The package sits at the repository's root, so each folder is a fixed path below :data:`ROOT_DIR`, wherever the
repository is checked out.
"""

from __future__ import annotations

import os

ROOT_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOGS_DIR = os.path.join(ROOT_DIR, "logs")  # training runs: logs/<experiment>/<run>/
RESOURCES_DIR = os.path.join(ROOT_DIR, "resources")
ROBOTS_DIR = os.path.join(RESOURCES_DIR, "robots")  # MJCF models, one folder per robot
POLICIES_DIR = os.path.join(RESOURCES_DIR, "policies")  # the shipped policies, one run folder each
RESULTS_DIR = os.path.join(ROOT_DIR, "docs", "results")  # evaluation results (JSONL, tables)
TOOLS_DIR = os.path.join(ROOT_DIR, "tools")  # shell scripts for GPU machines (tools/README.md)
