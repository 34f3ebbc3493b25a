"""Pure trajectory maths shared by prepare and predict: interpolation and kinematic features."""
