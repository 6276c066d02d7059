from setuptools import find_packages, setup

PACKAGE = "mocap_bridge"

setup(
    name=PACKAGE,
    version="0.2.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs the package's test/ with pytest
    zip_safe=True,
    entry_points={
        "console_scripts": [
            "mocap_bridge = mocap_bridge.node:main",
            "mocap_check = mocap_bridge.check:main",
        ],
    },
)
