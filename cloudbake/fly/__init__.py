"""The runtime: fly a camera through the clouds (README, "Flying through the clouds";
SkyWorks, FlightGear simgear `simgear/scene/sky/clouds3d/`, 2002–2005).

Pure maths (view.py, impostor.py, pool.py, schedule.py, path.py) has no GL in it; the drawing
sits on the bake's eye pass: render.py's frame loop over the cloud layer (layer.py) and one
object per mode (modes.py, dynamic.py), the quads (quads.py, atlas.py), objects and skybox.
The bake never imports this package.
"""
