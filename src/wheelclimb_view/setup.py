from glob import glob

from setuptools import find_packages, setup

package_name = "wheelclimb_view"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/layouts", glob("layouts/*.json")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="wheelclimb engineers",
    maintainer_email="engineers@wheelclimb.dev",
    description="Live view of the diagnostics in Foxglove (foxglove-sdk WebSocket server)",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "live_view = wheelclimb_view.node:main",
        ],
    },
)
