from glob import glob

from setuptools import find_packages, setup

PACKAGE = "swarm_experiment"

setup(
    name=PACKAGE,
    version="0.2.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        # the repository's launch/ (a symlink here), written from graph.py
        (f"share/{PACKAGE}/launch", glob("launch/*.yaml")),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs the package's test/ with pytest
    zip_safe=True,
    entry_points={
        "console_scripts": [
            "sim_run = swarm_experiment.sim_run:main",
            "real_run = swarm_experiment.real_run:main",
            "replay = swarm_experiment.replay:main",
            "batch = swarm_experiment.batch:main",
            "calibrate = swarm_experiment.calibrate:main",
            "sensitivity = swarm_experiment.sensitivity:main",
            "fit_model = swarm_experiment.fit_model:main",
            "paper_fit = swarm_experiment.paper_fit:main",
            "entanglement_causes = swarm_experiment.entanglement_causes:main",
            "report = swarm_experiment.report:main",
            "monitor = swarm_experiment.monitor:main",
            "launch_files = swarm_experiment.launch_files:main",
        ],
    },
)
