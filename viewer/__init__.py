"""Browser 3D playback with meshcat. Nothing below the viewer imports it."""
