"""ament_python package definition for octogripper_ros."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "octogripper_ros"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*", "bench", "bench.*"]),
    package_data={PACKAGE: ["model/data/*.npz"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/config/scenes", glob("config/scenes/*.yaml")),
        (f"share/{PACKAGE}/config/profiles", glob("config/profiles/*.yaml")),
        (f"share/{PACKAGE}/urdf", glob("urdf/*.xacro") + glob("urdf/*.yaml")),
        (f"share/{PACKAGE}/rviz", glob("rviz/*.rviz")),
        (f"share/{PACKAGE}/foxglove", glob("foxglove/*.json")),
    ],
    install_requires=["setuptools"],
    # colcon picks its pytest test step only for packages that name pytest as a test
    # dependency; without it `colcon test` ran unittest and found 0 tests.
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    maintainer="octogripper_ros maintainers",
    maintainer_email="octogripper@example.com",
    description="ROS 2 driver and controller stack for tapered soft grippers with suckers",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            f"driver_node = {PACKAGE}.nodes.entry:driver_node",
            f"sim_board_node = {PACKAGE}.nodes.entry:sim_board_node",
            f"task_node = {PACKAGE}.nodes.entry:task_node",
            f"recorder_node = {PACKAGE}.nodes.entry:recorder_node",
            f"phase_marker_node = {PACKAGE}.nodes.entry:phase_marker_node",
            f"octogripper-plot = {PACKAGE}.plot:main",
            "octogripper-model = octogripper_ros.model.cli:main",
        ],
        # Port names the driver resolves to boards this process starts (link/ports.py).
        "octogripper_ros.boards": [
            f"sim = {PACKAGE}.sim.factory:BOARD_PLUGIN",
            f"emulated = {PACKAGE}.emulated.factory:BOARD_PLUGIN",
        ],
    },
)
