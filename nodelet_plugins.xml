<!-- The nodelets of adr_imitation (rosrun nodelet declared_nodelets lists them). -->
<library path="lib/libadr_nodelets">
  <class name="adr_imitation/SimNodelet" type="adr_imitation::nodelets::SimNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The MuJoCo simulator (sim_node) in a nodelet manager.</description>
  </class>
  <class name="adr_imitation/PolicyServerNodelet"
         type="adr_imitation::nodelets::PolicyServerNodelet" base_class_type="nodelet::Nodelet">
    <description>The policy server (policy_server_node) in a nodelet manager.</description>
  </class>
  <class name="adr_imitation/EvaluatorNodelet" type="adr_imitation::nodelets::EvaluatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The closed-loop evaluator (evaluator_node) in a nodelet manager.</description>
  </class>
</library>
