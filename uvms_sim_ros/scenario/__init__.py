# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Paper scenarios: YAML scenario files, input profiles, offline runner, plots, checks, report.

``uvms_scenario fig4a`` runs one figure; ``uvms_scenario all`` runs every figure and writes
``report.md``. See README.md, section Scenarios.
"""

from uvms_sim_ros.scenario.profiles import (
                                            Constant,
                                            Profile,
                                            profile_from_mapping,
                                            Ramp,
                                            Sine,
                                            Step,
                                            Table,
)

__all__ = ['Constant', 'Profile', 'Ramp', 'Sine', 'Step', 'Table', 'profile_from_mapping']
