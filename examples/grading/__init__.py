"""Grading with the shadelab service: the assignment, the class, the platforms."""
