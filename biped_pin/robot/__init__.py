"""The robot: parameters (Table 2.1), URDF, the thesis robot, the registry, support polygons, dynamics terms."""
