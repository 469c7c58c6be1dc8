"""A small Cassie-like test biped (NOT the robot model): the joint names the simulator expects
(left/right hip_roll, hip_yaw, hip_pitch, knee, shin, tarsus, toe), a free pelvis, line feet, and a
joint-equality loop closure standing in for the achilles rod. Used by the sim tests so they exercise the
protocol, scenes and server without generated/model/cassie.xml."""
import os

LEG = """
  <body name="{s}_hip" pos="0 {y} -0.05">
    <joint name="{s}_hip_roll" axis="1 0 0" range="-0.35 0.35" damping="1" armature="0.06"/>
    <geom type="sphere" size="0.05" mass="1.5" contype="0" conaffinity="0"/>
    <body name="{s}_hip_yaw_link">
      <joint name="{s}_hip_yaw" axis="0 0 1" range="-0.38 0.38" damping="1" armature="0.06"/>
      <geom type="sphere" size="0.04" mass="1" contype="0" conaffinity="0"/>
      <body name="{s}_thigh">
        <joint name="{s}_hip_pitch" axis="0 1 0" range="-0.9 1.4" damping="1" armature="0.06"/>
        <geom type="capsule" fromto="0 0 0 0.06 0 -0.42" size="0.04" mass="5"/>
        <body name="{s}_knee_link" pos="0.06 0 -0.42">
          <joint name="{s}_knee" axis="0 1 0" range="-2.5 -0.3" damping="1" armature="0.06"/>
          <geom type="sphere" size="0.03" mass="0.7" contype="0" conaffinity="0"/>
          <body name="{s}_shin_link">
            <joint name="{s}_shin" axis="0 1 0" range="-0.35 0.35" stiffness="1500" damping="4"/>
            <geom type="capsule" fromto="0 0 0 -0.1 0 -0.42" size="0.03" mass="0.6"/>
            <body name="{s}_tarsus_link" pos="-0.1 0 -0.42">
              <joint name="{s}_tarsus" axis="0 1 0" range="-0.5 2.5" damping="0.5"/>
              <geom type="capsule" fromto="0 0 0 0.08 0 -0.4" size="0.025" mass="0.8"/>
              <body name="{s}_foot" pos="0.08 0 -0.4">
                <joint name="{s}_toe" axis="0 1 0" range="-1.2 1.2" damping="0.3" armature="0.02"/>
                <geom name="{s}_foot_geom" type="capsule" fromto="-0.08 0 -0.02 0.1 0 -0.02" size="0.015" mass="0.15"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>"""

XML = """<mujoco model="test_biped">
<compiler angle="radian"/>
<option timestep="0.0005"/>
<worldbody>
 <geom name="fixture_floor" type="plane" size="5 5 0.1"/>
 <body name="pelvis" pos="0 0 1.0">
  <freejoint name="base"/>
  <geom type="box" size="0.1 0.12 0.08" mass="12"/>
  {left}
  {right}
 </body>
</worldbody>
<equality>
 <joint joint1="left_tarsus" joint2="left_knee" polycoef="0.227 -1 0 0 0" solref="0.002 1" solimp="0.99 0.999 0.001"/>
 <joint joint1="right_tarsus" joint2="right_knee" polycoef="0.227 -1 0 0 0" solref="0.002 1" solimp="0.99 0.999 0.001"/>
</equality>
<keyframe>
 <key name="stand" qpos="0 0 1.0 1 0 0 0  0 0 0.5 -1.2 0 1.427 -0.6  0 0 0.5 -1.2 0 1.427 -0.6"/>
</keyframe>
</mujoco>
"""


def write_biped(path):
    """Writes the test biped MJCF to ``path`` and returns it."""
    xml = XML.format(left=LEG.format(s="left", y=0.135), right=LEG.format(s="right", y=-0.135))
    with open(path, "w") as f:
        f.write(xml)
    return str(path)


if __name__ == "__main__":
    import sys
    print(write_biped(sys.argv[1] if len(sys.argv) > 1 else os.path.join("/tmp", "mtc_test_biped.xml")))
