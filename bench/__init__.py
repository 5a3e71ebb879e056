# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Side-by-side benchmarks (issue 7): each claim is a ratio measured in one run."""
