# One composed observation vector (the policy's input), stamped with the time it describes.
Header header
float64[] data
