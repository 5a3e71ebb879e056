# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""`python -m artplan_ros` is the `artplan` command."""

import sys

from .cli import main

sys.exit(main())
