"""Reading and writing cells and plans: the TOML config (:mod:`deltaph.io.config`) and its commented
template (:mod:`deltaph.io.template`), the CSV, JSON and ROS exports (:mod:`deltaph.io.export`)
and the drives' joint conventions they apply (:mod:`deltaph.io.drive`)."""

from deltaph.io.config import Config, ConfigError, CycleSpec, load_config
from deltaph.io.drive import IDENTITY, DriveConvention, DriveStream, drive_arg
from deltaph.io.export import CSV_COLUMNS, controller_table, plan_summary, to_joint_trajectory_msg, write_csv, write_json
from deltaph.io.template import TEMPLATE, write_template

__all__ = [
    "CSV_COLUMNS",
    "IDENTITY",
    "TEMPLATE",
    "Config",
    "ConfigError",
    "CycleSpec",
    "DriveConvention",
    "DriveStream",
    "controller_table",
    "drive_arg",
    "load_config",
    "plan_summary",
    "to_joint_trajectory_msg",
    "write_csv",
    "write_json",
    "write_template",
]
