from glob import glob

from setuptools import find_packages, setup

PACKAGE = "cyborg_common"

setup(
    name=PACKAGE,
    version="0.2.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        # The repository's config/ (a symlink here): the one place every default lives.
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/config/arenas", glob("config/arenas/*.yaml")),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs the package's test/ with pytest
    zip_safe=True,
    entry_points={
        "console_scripts": [
            "topic_check = cyborg_common.topic_check:main",
            "estop = cyborg_common.operator_tools:estop_main",
            "goal = cyborg_common.operator_tools:goal_main",
        ],
    },
)
