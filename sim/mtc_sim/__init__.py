"""mtc_sim: a MuJoCo Cassie that speaks the robot's UDP protocol, on the paper's terrains, and behaves
like the robot (sim/README.md).

Modules: ``robot`` (Cassie's facts, from generated/robot/cassie_robot.json), ``protocol`` (the wire
format), ``wire`` (the one model-to-robot joint conversion), ``model`` (robot + scene composition,
spawn), ``scenes`` (terrains), ``robot_io`` (motors and sensors), ``perturb`` (hidden model
perturbations), ``sim`` (one simulated robot), ``server`` (the UDP loop), ``log`` / ``metrics``
(ground truth and its summary), ``drop`` (the passive check). CLI: ``__main__``.
"""
