#!/usr/bin/python3
"""A policy node in Python that drives the simulator in lockstep: the smallest complete example
of the simulator's contract (docs/simulator.md, "The lockstep contract").

It answers every adr_imitation/Observation on adr/observation with one adr_imitation/Action on
adr/action whose observation_stamp is the observation's header stamp; the simulator steps with
that action and publishes the next observation. The action here is a damping law on the last
observation value, clipped to the task's [-1, 1] action range.

  roslaunch adr_imitation evaluate.launch policy_server:=false &
  rosrun adr_imitation python_policy_node.py _gain:=0.5 _action_dim:=1
"""
import rospy
from adr_imitation.msg import Action, Observation


def main():
    rospy.init_node("python_policy")
    gain = float(rospy.get_param("~gain", 0.5))
    action_dim = int(rospy.get_param("~action_dim", 1))
    publisher = rospy.Publisher("adr/action", Action, queue_size=10)

    def answer(observation):
        value = -gain * observation.data[-1] if observation.data else 0.0
        action = Action()
        action.header.stamp = rospy.Time.now()
        action.observation_stamp = observation.header.stamp  # which observation it answers
        action.data = [max(-1.0, min(1.0, value))] * action_dim
        publisher.publish(action)

    rospy.Subscriber("adr/observation", Observation, answer, queue_size=10)
    rospy.spin()


if __name__ == "__main__":
    main()
