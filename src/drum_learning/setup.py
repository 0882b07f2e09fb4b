from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["drum_learning", "drum_learning.motion", "drum_learning.nets"], package_dir={"": "src"}))
