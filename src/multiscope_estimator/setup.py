"""ament_python setup for multiscope_estimator."""

from setuptools import find_packages, setup

PACKAGE = "multiscope_estimator"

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
    description="MultiSCOPE in-hand pose estimation of two grasped objects from joint states and wrist wrenches: a ROS-free numpy core (tool segmentation, CPFGrasp, SCOPE, MultiSCOPE) and a thin rclpy node.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": ["estimator_node = multiscope_estimator.node.estimator_node:main"]},
)
