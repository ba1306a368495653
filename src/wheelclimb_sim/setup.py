from glob import glob

from setuptools import find_packages, setup

package_name = "wheelclimb_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["params/*.yaml", "data/profiles/*", "data/*.npz"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/params", glob("wheelclimb_sim/params/*.yaml")),
        ("share/" + package_name + "/config", ["config/rig_node.yaml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="wheelclimb engineers",
    maintainer_email="engineers@wheelclimb.dev",
    description="Dynamic wheelclimb derailment model (FRA report WHSET) and simulated rig node",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "rig_node = wheelclimb_sim.rig.node:main",
            "wheelclimb-sim = wheelclimb_sim.cli:main",
            "wheelclimb-rig = wheelclimb_sim.rig_cli:main",
        ],
    },
)
