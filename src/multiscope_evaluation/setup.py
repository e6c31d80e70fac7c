"""ament_python setup for multiscope_evaluation."""

from setuptools import find_packages, setup

PACKAGE = "multiscope_evaluation"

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
    description="Evaluation of MultiSCOPE-ROS: accuracy trials (Dask), benchmarks, reliability harness.",
    license="Apache-2.0",
    tests_require=["pytest"],
)
