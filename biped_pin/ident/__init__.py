"""Identification of the robot's dynamic parameters, Appendix A's (A.15): the regressor, the base parameters, the fit."""
