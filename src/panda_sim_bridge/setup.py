"""ament_python setup for panda_sim_bridge."""

from setuptools import find_packages, setup

PACKAGE = "panda_sim_bridge"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="MultiSCOPE-ROS maintainers",
    maintainer_email="maintainers@multiscope-ros.org",
    description="Two simulated Franka Pandas in pybullet that publish joint states and external wrenches like the Franka drivers, and poke on command.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": ["sim_node = panda_sim_bridge.sim_node:main"]},
)
