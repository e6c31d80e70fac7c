"""ament_python setup for multiscope_bringup."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "multiscope_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml") + glob("config/*.json")),
        ("share/" + PACKAGE + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="MultiSCOPE-ROS maintainers",
    maintainer_email="maintainers@multiscope-ros.org",
    description="Parameter files and the multiscope command-line front end of MultiSCOPE-ROS.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "multiscope = multiscope_bringup.cli:main",
            "recorder_node = multiscope_bringup.ros.recorder_node:main",
            "replay_node = multiscope_bringup.ros.replay_node:main",
            "poke_executor = multiscope_bringup.ros.poke_executor_node:main",
        ]
    },
)
