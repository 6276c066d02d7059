from setuptools import find_packages, setup

PACKAGE = "cyborg_test_common"

setup(
    name=PACKAGE,
    version="0.2.0",
    packages=find_packages(exclude=["test"]),
    # the fixtures (a talker, slow and SIGINT-deaf processes, bags rosbag2 itself wrote)
    package_data={PACKAGE: ["fixtures/*.py", "fixtures/rosbag2/*", "fixtures/rosbag2/*/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs the package's test/ with pytest
    zip_safe=False,
)
