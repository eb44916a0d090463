# Installs scripts/quadplan_py through catkin_python_setup() (not for pip).
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["quadplan_py"], package_dir={"": "scripts"}))
