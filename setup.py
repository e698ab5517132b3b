"""Python package of agile_cell (installed by catkin_python_setup)."""
from setuptools import find_packages, setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=find_packages("src"),
    package_dir={"": "src"},
    package_data={"agile_cell.sim": ["urdf/*.urdf"]},
))
