string status
float32 width
float32 speed
float32 acc
float32 force
float32 force_finger0
float32 force_finger1
