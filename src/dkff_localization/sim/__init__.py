"""Scenario simulator: an independent numpy model of a vehicle driving a map, and its sensors.

Nothing here calls the localizer's C++ core, so that a bug shared by both cannot cancel itself out.
Modules: elevation (vertical clothoid height field), route (lanelet2 routing), trajectory (true state over
time), frames (rotations and mounts), geodesy (map <-> WGS84), sensors (vehicle sensors), camera (pinhole,
image points and Hesse lines), detections (3D landmarks, misses and false detections), scenario (the
configured set of sensors and its event loop), town (the synthetic demo town).
"""
