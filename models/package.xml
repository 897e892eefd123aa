<?xml version="1.0"?>
<package format="2">
  <name>tactile_drake</name>
  <version>0.1.0</version>
  <description>Models of the 11-dof humanoid arm with optical three-axis tactile
    fingertips, the objects of the Yussof/Ohka experiments, and their scenes.</description>
  <maintainer email="tactile_drake@example.invalid">tactile_drake</maintainer>
  <license>BSD-3-Clause</license>
</package>
