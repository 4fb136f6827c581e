# One action vector. observation_stamp is the header stamp of the observation it answers, so a
# consumer can measure latency and a lockstep simulator can match answer to question.
Header header
time observation_stamp
float64[] data
