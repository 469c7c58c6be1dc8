"""mtc_sim: a MuJoCo Cassie that speaks the robot's UDP protocol, on the paper's terrains.

Modules: ``protocol`` (the wire format), ``model`` (robot + scene composition), ``scenes`` (terrains),
``robot_io`` (motors and sensors), ``sim`` (one simulated robot), ``server`` (the UDP loop),
``log`` / ``metrics`` (ground truth and its summary), ``drop`` (the passive check). CLI: ``__main__``.
"""
