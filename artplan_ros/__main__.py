"""`python -m artplan_ros` is the `artplan` command."""

import sys

from .cli import main

sys.exit(main())
