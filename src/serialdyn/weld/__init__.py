"""The weld pipeline as a library: seam, inverse kinematics, dynamics, diagnostics and process metrics."""
