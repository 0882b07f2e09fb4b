from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(
    **generate_distutils_setup(
        packages=[
            "drum_learning",
            "drum_learning.data",
            "drum_learning.evaluation",
            "drum_learning.io",
            "drum_learning.motion",
            "drum_learning.nets",
            "drum_learning.ros",
        ],
        package_dir={"": "src"},
    )
)
