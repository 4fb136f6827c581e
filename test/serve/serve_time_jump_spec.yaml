# The simulator's bags' data spec: the whole observation from one adr_imitation/Observation
# topic, named absolutely as the recorder saw it (the server resolves it in its namespace).
observation:
  - topic: /adr/observation
    type: adr_imitation/Observation
action:
  topic: /adr/action
  type: adr_imitation/Action
max_slop: 0.05
